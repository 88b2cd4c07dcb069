"""Validates model files against the XML Schema with two validators the project did not write:
xmlschema (pure Python, XSD 1.0 mode) and lxml (libxml2's, what xmllint uses).

Usage: python check.py SCHEMA.xsd FILE...; prints one JSON object per file:
{"file": ..., "xmlschema": null or the reason it is invalid, "lxml": likewise}.
"""

import json
import sys

import xmlschema
from lxml import etree


def main():
    schema_path, files = sys.argv[1], sys.argv[2:]
    python_schema = xmlschema.XMLSchema10(schema_path)
    libxml2_schema = etree.XMLSchema(etree.parse(schema_path))
    for f in files:
        result = {"file": f, "xmlschema": None, "lxml": None}
        try:
            python_schema.validate(f)
        except xmlschema.XMLSchemaValidationError as e:
            result["xmlschema"] = f"{e.reason} (at {e.path})"
        except Exception as e:  # not well-formed XML
            result["xmlschema"] = str(e).strip().splitlines()[0]
        try:
            # Internal entities only, nothing from a network.
            parser = etree.XMLParser(resolve_entities="internal", no_network=True)
            doc = etree.parse(f, parser)
            if not libxml2_schema.validate(doc):
                result["lxml"] = str(libxml2_schema.error_log.last_error)
        except etree.XMLSyntaxError as e:
            result["lxml"] = str(e)
        print(json.dumps(result))


main()

//! Values that remember where in the file they were read.
//!
//! Spans serve diagnostics and the format-preserving patch only: they are invisible to serde,
//! to the JSON Schema, and to equality, so a document read from XML equals the same document
//! written and read back.

use crate::diagnostic::Span;
use schemars::{JsonSchema, Schema, SchemaGenerator};
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::borrow::Cow;
use std::ops::Deref;

/// A value and the span of its text in the source.
#[derive(Clone, Debug, Default)]
pub struct Spanned<T> {
    pub value: T,
    pub span: Span,
}

impl<T> Spanned<T> {
    pub fn new(value: T, span: Span) -> Self {
        Spanned { value, span }
    }

    /// Stands in for a value that failed to read (already reported), so reading can go on
    /// without a cascade of follow-on errors: rules stay silent about poisoned values.
    pub fn poisoned() -> Self
    where
        T: Default,
    {
        Spanned {
            value: T::default(),
            span: Span::POISONED,
        }
    }

    pub fn is_poisoned(&self) -> bool {
        self.span == Span::POISONED
    }

    /// A value made in code, with no place in a file.
    pub fn bare(value: T) -> Self {
        Spanned {
            value,
            span: Span::default(),
        }
    }
}

impl<T> Deref for Spanned<T> {
    type Target = T;
    fn deref(&self) -> &T {
        &self.value
    }
}

impl<T: PartialEq> PartialEq for Spanned<T> {
    fn eq(&self, other: &Self) -> bool {
        self.value == other.value
    }
}

impl<T: Serialize> Serialize for Spanned<T> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.value.serialize(s)
    }
}

impl<'de, T: Deserialize<'de>> Deserialize<'de> for Spanned<T> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        T::deserialize(d).map(Spanned::bare)
    }
}

impl<T: JsonSchema> JsonSchema for Spanned<T> {
    fn inline_schema() -> bool {
        T::inline_schema()
    }
    fn schema_name() -> Cow<'static, str> {
        T::schema_name()
    }
    fn schema_id() -> Cow<'static, str> {
        T::schema_id()
    }
    fn json_schema(generator: &mut SchemaGenerator) -> Schema {
        T::json_schema(generator)
    }
}

/// `.or_poison()`: the value, or a poisoned stand-in when it could not be read.
pub trait OrPoison<T> {
    fn or_poison(self) -> Spanned<T>;
}

impl<T: Default> OrPoison<T> for Option<Spanned<T>> {
    fn or_poison(self) -> Spanned<T> {
        self.unwrap_or_else(Spanned::poisoned)
    }
}

/// Where an element's start tag is; ignored by equality like every span.
#[derive(Clone, Copy, Debug, Default)]
pub struct At(pub Span);

impl PartialEq for At {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

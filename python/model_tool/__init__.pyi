"""Type hints of the `model_tool` package (docs/python.md)."""

import os
from typing import Any, Literal, Mapping, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

#: A CSV file's path, rows (mappings of column to value) or columns (a mapping of lists).
Table = Union[str, os.PathLike[str], Sequence[Mapping[str, Any]], Mapping[str, Sequence[Any]]]

TARGET_COLUMNS: tuple[str, ...]

class ModelError(Exception):
    """A model, targets or poses the tool cannot use, or a run that failed."""

    diagnostics: list[Diagnostic]

class Diagnostic:
    """One problem found in a file, as `model-tool validate` prints it."""

    @property
    def file(self) -> str: ...
    @property
    def line(self) -> int: ...
    @property
    def column(self) -> int: ...
    @property
    def severity(self) -> Literal["error", "warning"]: ...
    @property
    def message(self) -> str: ...

class Model:
    """A loaded, valid model."""

    @property
    def path(self) -> str: ...
    @property
    def name(self) -> str: ...
    @property
    def muscles(self) -> list[str]: ...
    @property
    def coordinates(self) -> list[str]: ...
    @property
    def protocols(self) -> list[str]: ...
    @property
    def text(self) -> str: ...
    def validate(self) -> list[Diagnostic]: ...

class FitResult:
    """A finished fit."""

    @property
    def result(self) -> dict[str, Any]: ...
    @property
    def json(self) -> str: ...
    @property
    def text(self) -> str: ...
    @property
    def converged(self) -> bool: ...
    @property
    def total_abs_error_pct(self) -> float: ...
    def write(self, path: Union[str, os.PathLike[str]], allow_unconverged: bool = False) -> None: ...

def load(path: Union[str, os.PathLike[str]]) -> Model: ...
def validate(path: Union[str, os.PathLike[str]]) -> list[Diagnostic]: ...
def simulate(
    model: Model,
    targets: Table,
    method: Literal["thesis", "static", None] = None,
    gravity: bool = False,
) -> dict[str, Any]: ...
def fit(
    model: Model,
    targets: Table,
    exercises: Union[str, Sequence[str], None] = None,
    seed: int = 1,
    restarts: int = 8,
    starts: int = 1,
    params: Union[str, Sequence[Literal["lom", "lst"]], None] = None,
    method: Literal["thesis", "static", None] = None,
    gravity: bool = False,
    max_iterations: int = 60,
) -> FitResult: ...
def inspect(model: Model, poses: Union[Table, None] = None) -> dict[str, Any]: ...

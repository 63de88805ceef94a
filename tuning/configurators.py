"""The configurator table: every source of tuned configurations, in one place.

An entry names the configurator (as params.yaml's ``tuning.configurators``, ``flyover tune
--configurator`` and the tunings' files spell it), the function building its SMAC3 facade
(:mod:`flyover.tuning.tuner`), the facade's name in TUNED.json, its help line, and what the report
calls and draws it with (its variants' name part and label, its colour). The command line, the
params check, the tuner, the variants, the figures and the tables read it here; the module imports
nothing heavy. Adding a configurator is one entry here and its facade function in tuner.py.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

from flyover.core.errors import InputError


@dataclass(frozen=True)
class Configurator:
    name: str
    facade: str  # "module:function" of (settings, scenario, trial, common arguments) -> the facade
    facade_name: str  # SMAC3's name of the facade, as TUNED.json records it
    help: str  # what it does, for --configurator's help
    suffix: str  # its variants' name part (NAME_SUFFIX, SET_SUFFIX)
    label: str  # its variants' label in the tables ("random-tuned")
    colour: str  # its tuning curves' and variants' colour in the figures
    original: bool = False  # SMAC3's MAC: the study's tuned variants, whose files predate configurators

    def build(self, settings, scenario, trial, common: dict):
        module, _, name = self.facade.partition(":")
        return getattr(importlib.import_module(module), name)(settings, scenario, trial, common)


_TUNER = "flyover.tuning.tuner"
TABLE: dict[str, Configurator] = {
    entry.name: entry
    for entry in (
        Configurator(
            "mac",
            f"{_TUNER}:mac_facade",
            "AlgorithmConfigurationFacade",
            "SMAC3's algorithm-configuration facade (random forest, expected improvement)",
            suffix="tuned",
            label="tuned",
            colour="tab:blue",
            original=True,
        ),
        Configurator(
            "random",
            f"{_TUNER}:random_facade",
            "RandomFacade",
            "configurations sampled at random (SMAC3's random facade) with the same intensifier, runs and budget",
            suffix="random",
            label="random-tuned",
            colour="tab:purple",
        ),
    )
}
CONFIGURATORS = tuple(TABLE)
DEFAULT_CONFIGURATOR = next(entry.name for entry in TABLE.values() if entry.original)  # "mac"


def configurator(name: str) -> Configurator:
    """The entry of ``name``; a one-line InputError naming the known ones otherwise."""
    if name not in TABLE:
        raise InputError(f"unknown configurator {name!r} (choose from {', '.join(CONFIGURATORS)})")
    return TABLE[name]


def help_text() -> str:
    """--configurator's help: each configurator and what it does, the default first."""
    return "; ".join(
        f"{entry.name}: {entry.help}" + (" (default)" if entry.original else "") for entry in TABLE.values()
    )

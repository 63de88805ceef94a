"""Stage 1 of the study: instances in (the public .mat files, or generated ones), instances out."""

from flyover.core.errors import InputError
from flyover.instances.matfile import load, save
from flyover.instances.model import Instance

__all__ = ["Instance", "InputError", "load", "save"]

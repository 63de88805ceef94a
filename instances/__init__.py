"""Stage 1 of the study: instances in (the public .mat files, or generated ones), instances out."""

from instances.errors import InputError
from instances.model import Instance
from instances.matfile import load, save

__all__ = ["Instance", "InputError", "load", "save"]

"""Stage 1 of the study: instances in (the public .mat files, or generated ones), instances out."""

from flyover.errors import InputError
from flyover.instances.model import Instance
from flyover.instances.matfile import load, save

__all__ = ["Instance", "InputError", "load", "save"]

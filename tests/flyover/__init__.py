"""Tests of the flyover command, its writer and its import rules."""

"""The study's report: Table I and II, figures, metrics and the assembled results/README.md."""

"""Reports from run logs: metrics, tables, figures, claims, the study, aggregates. Imports
``algos.core`` only, so it never loads a method."""

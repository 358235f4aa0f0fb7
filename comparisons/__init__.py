"""Cross-method comparisons, pytest gates and the verification report."""

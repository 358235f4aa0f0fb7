"""N-mode truncated (assumed-modes) state-space model."""

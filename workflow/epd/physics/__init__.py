"""Physics core: pure, vectorised numpy functions in SI units (see docs/architecture.md)."""

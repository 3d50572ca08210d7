"""Matplotlib figures (Agg backend, no pyplot state): one module per figure."""

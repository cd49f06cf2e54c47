"""Figures only: Matplotlib ``Figure`` objects on the Agg canvas (no HTML, no pyplot or global state)."""

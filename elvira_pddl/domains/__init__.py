"""The box-stacking and navigation domain and its compilation to planning problems."""

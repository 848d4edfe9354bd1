"""Figures (matplotlib), the filmstrip and the rerun recording: pictures of results, no HTML."""

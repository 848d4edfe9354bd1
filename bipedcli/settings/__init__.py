"""The config schema (every field marked as the paper's or our assumption) and the assumption tables read from it."""

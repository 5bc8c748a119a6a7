"""Helpers the Python tests share (on the path through pytest's ``pythonpath``)."""

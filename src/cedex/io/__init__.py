"""File I/O: atomic writes and the HDF5 schemas of docs/design.md's file contracts."""

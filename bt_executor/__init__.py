"""The import root: each folder of the repository is linked here as ``bt_executor.<folder>``."""

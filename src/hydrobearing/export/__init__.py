"""Exports of solver results to the layouts other tools read (``ross``: ROSS ``BearingElement`` arrays)."""

from .ross import ross_bearing_dict, write_ross_json

__all__ = ["ross_bearing_dict", "write_ross_json"]

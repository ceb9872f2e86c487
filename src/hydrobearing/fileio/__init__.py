"""Files in and out, one rule each.

Module map:

- ``toml``      the one TOML reader: open, parse, refuse unknown keys, name the file and the key
- ``json``      strict JSON (no NaN or Infinity tokens): NaN as null, infinities refused
- ``checksum``  SHA-256 of the files a dataset or a surrogate writes, verified when read back
"""

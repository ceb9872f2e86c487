"""What a job needs from the machine.

Module map:

- ``executor``  the one chunked executor (process pool, Dask, or this process) of datasets and UQ
- ``memory``    memory estimates of grids, designs and studies, refused above a user-settable limit
"""

"""The pipeline that grades one submission, and the batches that grade a class (locally or on Dask)."""

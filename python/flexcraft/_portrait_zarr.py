"""A portrait's Zarr store as the Dask backend writes it (``portrait(...,
backend="dask", out="p.zarr")``), opened as a lazy ``xarray.Dataset``."""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from .errors import ModelError

__all__ = ["AXES", "DONE", "open_dataset"]

AXES = ("x", "y", "z")
#: The per-block done marker: a subgroup, invisible to xarray.
DONE = "flexcraft_progress/done"


def open_dataset(path: str | os.PathLike[str]) -> Any:
    """A Zarr portrait as a lazy, dask-backed ``xarray.Dataset``.

    Parameters
    ----------
    path : str or os.PathLike
        A store written by ``portrait(..., backend="dask", out="p.zarr")``.

    Returns
    -------
    xarray.Dataset
        Variables ``omega`` (rad/s), ``k`` (dimensionless), ``alpha_c`` (rad),
        ``lfs``, ``dominant`` (and ``mac`` when tracked) over the grid dims,
        ``mode`` (and ``axis``); attribute ``flexcraft`` holds the portrait's
        metadata as JSON.

    Raises
    ------
    ModelError
        When the store is not a flexcraft portrait, or the run that writes it
        has not finished (run the same ``portrait`` call again to resume it).
    """
    import xarray as xr
    import zarr

    path = os.fspath(path)
    attrs = dict(zarr.open_group(path, mode="r").attrs)
    if "flexcraft_key" not in attrs:
        raise ModelError(path, "not a flexcraft Zarr portrait")
    done = np.asarray(zarr.open_array(store=path, path=DONE, mode="r")[...])
    if not done.all():
        raise ModelError(path, f"unfinished: {int(done.sum())} of {done.size} chunks written; run the same "
                               "portrait(..., out=path) call again to resume it")
    ds = xr.open_zarr(path, consolidated=False)
    return ds.assign_coords(axis=list(AXES)) if "axis" in ds.dims else ds

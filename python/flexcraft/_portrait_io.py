"""Storage of portraits: output arrays in memory or streamed to memory-mapped
``.npy`` files, and atomic uncompressed ``.npz`` files (written under a temporary
name, then renamed), memory-mappable member by member."""

from __future__ import annotations

import io
import json
import os
import secrets
import shutil
import zipfile
from typing import Any

import numpy as np

ARRAYS = ("omega", "k", "alpha_c", "lfs", "dominant", "mac")
DTYPES = {"omega": float, "k": float, "alpha_c": float, "lfs": bool, "dominant": np.int64, "mac": float}


def tmp_name(path: str, suffix: str) -> str:
    directory, base = os.path.split(os.path.abspath(path))
    return os.path.join(directory, f".{base}.{secrets.token_hex(6)}{suffix}")


class Store:
    """Output arrays, in memory or as memory-mapped .npy files beside ``out``."""

    def __init__(self, out: Any, shape: tuple[int, ...]) -> None:
        self.out = None if out is None else os.fspath(out)
        if self.out is not None and not os.path.isdir(os.path.dirname(os.path.abspath(self.out))):
            raise FileNotFoundError(2, "No such directory", os.path.dirname(os.path.abspath(self.out)))
        self.shape = shape
        self.dir = None if self.out is None else tmp_name(self.out, ".partial")
        self.data: dict[str, np.ndarray] = {}

    def _alloc(self, name: str, shape: tuple[int, ...], dtype: Any) -> np.ndarray:
        # No fill: every point is written before the arrays are read.
        if self.dir is None:
            return np.empty(shape, dtype=dtype)
        if not os.path.isdir(self.dir):
            os.mkdir(self.dir)
        return np.lib.format.open_memmap(os.path.join(self.dir, f"{name}.npy"), mode="w+", dtype=dtype, shape=shape)

    def allocate(self, n_modes: int, n_axes: int, tracked: bool) -> dict[str, np.ndarray]:
        """The output arrays, flat over the grid (row-major), for the core to write
        into: ``omega`` (n, n_modes), ``k``, ``alpha_c``, ``lfs`` (n, n_modes,
        n_axes), ``dominant`` (n, n_axes) and, when ``tracked``, ``mac`` (n, n_modes)."""
        n = int(np.prod(self.shape))
        per = (n, n_modes, n_axes)
        shapes = {"omega": (n, n_modes), "k": per, "alpha_c": per, "lfs": per, "dominant": (n, n_axes)}
        if tracked:
            shapes["mac"] = (n, n_modes)
        self.data = {name: self._alloc(name, shape, DTYPES[name]) for name, shape in shapes.items()}
        return self.data

    def write(self, c: dict[str, Any]) -> None:
        """Store one chunk of results at its grid indices ``c["index"]``."""
        n = int(np.prod(self.shape))
        if not self.data:
            for name in ARRAYS:
                if c[name] is not None:
                    self.data[name] = self._alloc(name, (n, *c[name].shape[1:]), DTYPES[name])
        for name, arr in self.data.items():
            arr[c["index"]] = c[name]

    def arrays(self, axis: str | None) -> dict[str, Any]:
        """The arrays reshaped to grid + per-point shape (single-axis ones squeezed)."""
        out: dict[str, Any] = {"mac": None}
        for name, arr in self.data.items():
            a = arr.reshape(*self.shape, *arr.shape[1:])
            if axis is not None and name in ("k", "alpha_c", "lfs", "dominant"):
                a = a[..., 0]
            out[name] = a
        return out

    def finish(self, result: Any) -> None:
        """Pack the streamed arrays of the finished portrait ``result`` (its
        coordinates, metadata and array shapes) into the ``.npz`` at ``out``."""
        assert self.out is not None and self.dir is not None
        coords, meta = result.coords, result._meta()
        shapes = {name: getattr(result, name).shape for name in ARRAYS if getattr(result, name) is not None}
        for arr in self.data.values():
            if isinstance(arr, np.memmap):
                arr.flush()
        extra = {f"coord_{i}": np.asarray(v) for i, v in enumerate(coords.values())}
        files = {name: os.path.join(self.dir, f"{name}.npy") for name in self.data}
        write_npz(self.out, extra, meta, files=files, shapes=shapes)
        self.data.clear()
        shutil.rmtree(self.dir, ignore_errors=True)

    def abort(self) -> None:
        self.data.clear()
        if self.dir is not None:
            shutil.rmtree(self.dir, ignore_errors=True)


def write_npz(path: str, arrays: dict[str, np.ndarray], meta: dict[str, Any], *,
               files: dict[str, str] | None = None, shapes: dict[str, tuple[int, ...]] | None = None) -> None:
    """An uncompressed .npz written under a temporary name, then renamed over ``path``.

    ``files`` are .npy files copied in as members (reshaped to ``shapes``).
    """
    tmp = tmp_name(path, ".tmp")
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_STORED, allowZip64=True) as z:
            z.writestr("meta.npy", _npy_bytes(np.array(json.dumps(meta))))
            for name, arr in arrays.items():
                with z.open(f"{name}.npy", "w", force_zip64=True) as fh:
                    np.lib.format.write_array(fh, np.asarray(arr), allow_pickle=False)
            for name, src in (files or {}).items():
                arr = np.load(src, mmap_mode="r").reshape((shapes or {})[name])
                with z.open(f"{name}.npy", "w", force_zip64=True) as fh:
                    np.lib.format.write_array(fh, arr, allow_pickle=False)
                del arr
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def _npy_bytes(arr: np.ndarray) -> bytes:
    buf = io.BytesIO()
    np.lib.format.write_array(buf, arr, allow_pickle=False)
    return buf.getvalue()


def mmap_member(path: str, z: zipfile.ZipFile, info: zipfile.ZipInfo) -> np.ndarray:
    """Memory-map one stored (uncompressed) .npy member of a zip file."""
    with open(path, "rb") as fh:
        fh.seek(info.header_offset)
        local = fh.read(30)
        name_len, extra_len = int.from_bytes(local[26:28], "little"), int.from_bytes(local[28:30], "little")
        start = info.header_offset + 30 + name_len + extra_len
        fh.seek(start)
        version = np.lib.format.read_magic(fh)
        header = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
        shape, fortran, dtype = header(fh)
        offset = fh.tell()
    if shape == () or 0 in shape:
        return np.load(z.open(info), allow_pickle=False)
    return np.memmap(path, dtype=dtype, mode="r", offset=offset, shape=shape, order="F" if fortran else "C")

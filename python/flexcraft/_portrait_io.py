"""Storage of portraits (dynamic and margin portraits alike): output arrays in
memory or streamed to memory-mapped ``.npy`` files, and atomic uncompressed
``.npz`` files (written under a temporary name, then renamed), memory-mappable
member by member.

A streamed run keeps its arrays in a hidden folder beside ``out`` named by the
digest of its inputs (``.p.npz.<key>.partial``), with the number of points
finished so far. An interrupted run (a killed process) leaves that folder; the
next run of the same inputs resumes from it, and any run with the same ``out``
removes the folders of other inputs whose process is gone, saying so.
"""

from __future__ import annotations

import glob
import io
import json
import os
import shutil
import warnings
import zipfile
from collections.abc import Sequence
from typing import Any

import numpy as np

from ._atomic import atomic_path, hidden_name, write_bytes
from ._progress import Progress
from .errors import FlexcraftWarning, ModelError

CORE = ("omega", "k", "alpha_c", "lfs", "dominant", "mac")
#: The LFS margins of :func:`flexcraft.lfs.margins`, which the core computes with the rows.
MARGINS = ("k_margin", "frequency_margin", "significance_margin", "lfs_margin")
ARRAYS = CORE + MARGINS
DTYPES = {"omega": float, "k": float, "alpha_c": float, "lfs": bool, "dominant": np.int64, "mac": float,
          **{name: float for name in MARGINS}}
#: Per control axis (squeezed in a single-axis portrait).
PER_AXIS = ("k", "alpha_c", "lfs", "dominant", *MARGINS)
_OWNER, _PROGRESS = "owner", "progress.json"


class Store:
    """Output arrays, in memory or as memory-mapped .npy files beside ``out``.

    Parameters
    ----------
    out : path or None
        The ``.npz`` to stream to (None: arrays in memory).
    shape : tuple of int
        The grid.
    key : str
        Digest of every input that determines the values (names the partial folder).
    line : int
        Points per tracked line in visiting order (1 untracked): a resumed run
        starts at a line's first point, where tracking needs no predecessor.
    dtypes : mapping of str to dtype, optional
        The stored dtype of every array :meth:`write` allocates (default: a
        dynamic portrait's).
    """

    def __init__(self, out: Any, shape: tuple[int, ...], key: str = "", line: int = 1,
                 dtypes: dict[str, Any] | None = None) -> None:
        self.out = None if out is None else os.fspath(out)
        if self.out is not None and not os.path.isdir(os.path.dirname(os.path.abspath(self.out))):
            raise FileNotFoundError(2, "No such directory", os.path.dirname(os.path.abspath(self.out)))
        self.shape = shape
        self.line = line
        self.dir = None if self.out is None else hidden_name(self.out, f"{key[:16]}.partial")
        self.resumed = False
        self.dtypes = DTYPES if dtypes is None else dtypes
        self.data: dict[str, np.ndarray] = {}

    def open(self, *, resume: bool = True) -> int:
        """Prepare the partial folder; the first point (visiting order) left to compute.

        Removes the partial folders of other inputs for the same ``out`` whose run
        is gone, and resumes this one's if an earlier run was killed (or removes it
        too when not ``resume``: a run whose points arrive out of order), warning
        (:class:`~flexcraft.errors.FlexcraftWarning`) about either.

        Raises
        ------
        ModelError
            When a live process is writing this very portrait.
        """
        if self.dir is None:
            return 0
        # Exactly the names this class gives (16 hex digits), not another out's.
        pattern = glob.escape(hidden_name(self.out, "")) + "[0-9a-f]" * 16 + ".partial"
        for other in sorted(glob.glob(pattern)):
            if (other != self.dir or not resume) and not _alive(other):
                shutil.rmtree(other, ignore_errors=True)
                warnings.warn(f"{self.out}: removed {os.path.basename(other)}, left by an interrupted run of "
                              "other inputs", FlexcraftWarning, stacklevel=3)
        start = 0
        if os.path.isdir(self.dir):
            if _alive(self.dir):
                raise ModelError("out", f"{self.out} is being written by another process ({_owner(self.dir)}); "
                                        "wait for it to finish or choose another path")
            start = _done(self.dir) // self.line * self.line
            if start == 0:
                shutil.rmtree(self.dir, ignore_errors=True)
            else:
                self.resumed = True
                warnings.warn(f"{self.out}: resuming an interrupted run of the same inputs at point {start} of "
                              f"{int(np.prod(self.shape))}", FlexcraftWarning, stacklevel=3)
        os.makedirs(self.dir, exist_ok=True)
        write_bytes(os.path.join(self.dir, _OWNER), _me().encode())
        return start

    def _alloc(self, name: str, shape: tuple[int, ...], dtype: Any) -> np.ndarray:
        # No fill: every point is written before the arrays are read. A resumed
        # run reopens what it had.
        if self.dir is None:
            return np.empty(shape, dtype=dtype)
        path = os.path.join(self.dir, f"{name}.npy")
        if self.resumed:
            if not os.path.exists(path):
                raise ModelError("out", f"{self.dir} holds no {name} (a run of another flexcraft version): "
                                        "remove the folder to start afresh")
            arr = np.lib.format.open_memmap(path, mode="r+")
            if arr.shape != shape or arr.dtype != np.dtype(dtype):
                raise ModelError("out", f"{self.dir} holds {name} of shape {arr.shape}, expected {shape}: "
                                        "remove the folder to start afresh")
            return arr
        return np.lib.format.open_memmap(path, mode="w+", dtype=dtype, shape=shape)

    def allocate(self, n_modes: int, n_axes: int, tracked: bool) -> dict[str, np.ndarray]:
        """The output arrays, flat over the grid (row-major), for the core to write
        into: ``omega`` (n, n_modes), ``k``, ``alpha_c``, ``lfs`` and the per-mode
        margins (n, n_modes, n_axes), ``lfs_margin`` and ``dominant`` (n, n_axes)
        and, when ``tracked``, ``mac`` (n, n_modes)."""
        n = int(np.prod(self.shape))
        per = (n, n_modes, n_axes)
        shapes = {"omega": (n, n_modes), "k": per, "alpha_c": per, "lfs": per, "dominant": (n, n_axes),
                  "k_margin": per, "frequency_margin": per, "significance_margin": per, "lfs_margin": (n, n_axes)}
        if tracked:
            shapes["mac"] = (n, n_modes)
        self.data = {name: self._alloc(name, shape, DTYPES[name]) for name, shape in shapes.items()}
        return self.data

    def mark(self, stop: int) -> None:
        """Record that the points before ``stop`` (visiting order) are stored:
        their arrays are flushed to disk before the count is."""
        if self.dir is None:
            return
        for arr in self.data.values():
            if isinstance(arr, np.memmap):
                arr.flush()
        write_bytes(os.path.join(self.dir, _PROGRESS), json.dumps({"done": stop}).encode())

    def fill(self, start: int, progress: Any, *, desc: str, long: bool, run: Any) -> None:
        """Compute the points from ``start`` (what :meth:`open` returned) on:
        ``run(done)`` calls ``done(first, count)`` once a chunk is stored, which
        records it (:meth:`mark`) and advances the progress bar (``progress``
        as the sweeps take it; ``long``: more than one chunk)."""
        bar = Progress(progress, int(np.prod(self.shape)), desc=desc, unit="points", long=long)
        try:
            if start:
                bar.advance(start)

            def done(first: int, count: int) -> None:
                self.mark(first + count)
                bar.advance(count)

            run(done)
        finally:
            bar.close()

    def write(self, c: dict[str, Any]) -> None:
        """Store one chunk of results at its grid indices ``c["index"]``: every
        array of ``dtypes`` that ``c`` holds (allocated at the first chunk, per
        point as there; a resumed run reopens them)."""
        n = int(np.prod(self.shape))
        if not self.data:
            for name, dtype in self.dtypes.items():
                if c.get(name) is not None:
                    self.data[name] = self._alloc(name, (n, *c[name].shape[1:]), dtype)
        for name, arr in self.data.items():
            if c[name].shape[1:] != arr.shape[1:]:
                raise ModelError("sweeps", f"{name} has per-point shape {c[name].shape[1:]} here, "
                                           f"{arr.shape[1:]} elsewhere: the number of flexure modes changes "
                                           "across the grid; keep the sweep inside the physical range")
            arr[c["index"]] = c[name]

    def grid_arrays(self) -> dict[str, np.ndarray]:
        """The arrays reshaped to grid + per-point shape."""
        return {name: arr.reshape(*self.shape, *arr.shape[1:]) for name, arr in self.data.items()}

    def arrays(self, axis: str | None) -> dict[str, Any]:
        """A dynamic portrait's arrays reshaped to grid + per-point shape (single-axis ones squeezed)."""
        out: dict[str, Any] = {"mac": None}
        for name, a in self.grid_arrays().items():
            out[name] = a[..., 0] if axis is not None and name in PER_AXIS else a
        return out

    def finish(self, result: Any) -> None:
        """Pack the streamed arrays of the finished portrait ``result`` (its
        coordinates, metadata and array shapes) into the ``.npz`` at ``out``."""
        assert self.out is not None and self.dir is not None
        coords, meta = result.coords, result._meta()
        shapes = {name: getattr(result, name).shape for name in self.data}
        for arr in self.data.values():
            if isinstance(arr, np.memmap):
                arr.flush()
        extra = {f"coord_{i}": np.asarray(v) for i, v in enumerate(coords.values())}
        files = {name: os.path.join(self.dir, f"{name}.npy") for name in self.data}
        write_npz(self.out, extra, meta, files=files, shapes=shapes)
        self.data.clear()
        shutil.rmtree(self.dir, ignore_errors=True)

    def abort(self) -> None:
        """Remove the partial folder: the run stopped in this process (an error,
        Ctrl-C), so nothing is left behind; only a killed process leaves one."""
        self.data.clear()
        if self.dir is not None:
            shutil.rmtree(self.dir, ignore_errors=True)


def _me() -> str:
    """This process: its id and, where the system says, its start time (ids are reused)."""
    return f"{os.getpid()} {_started(os.getpid())}"


def _started(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/stat", "rb") as fh:
            return fh.read().rsplit(b")", 1)[1].split()[19].decode()
    except (OSError, IndexError):
        return ""


def _owner(folder: str) -> str:
    try:
        with open(os.path.join(folder, _OWNER)) as fh:
            return fh.read().strip()
    except OSError:
        return ""


def _alive(folder: str) -> bool:
    """Whether the process that wrote ``folder`` still runs."""
    pid, _, started = _owner(folder).partition(" ")
    if not pid.isdigit():
        return False
    try:
        os.kill(int(pid), 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return not started or started == _started(int(pid))


def _done(folder: str) -> int:
    try:
        with open(os.path.join(folder, _PROGRESS)) as fh:
            return int(json.load(fh)["done"])
    except (OSError, ValueError, KeyError, TypeError):
        return 0


def write_npz(path: str, arrays: dict[str, np.ndarray], meta: dict[str, Any], *,
               files: dict[str, str] | None = None, shapes: dict[str, tuple[int, ...]] | None = None) -> None:
    """An uncompressed .npz written under a temporary name, then renamed over ``path``.

    ``files`` are .npy files copied in as members (reshaped to ``shapes``).
    """
    with atomic_path(path) as tmp, zipfile.ZipFile(tmp, "w", zipfile.ZIP_STORED, allowZip64=True) as z:
        z.writestr("meta.npy", _npy_bytes(np.array(json.dumps(meta))))
        for name, arr in arrays.items():
            with z.open(f"{name}.npy", "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, np.asarray(arr), allow_pickle=False)
        for name, src in (files or {}).items():
            arr = np.load(src, mmap_mode="r").reshape((shapes or {})[name])
            with z.open(f"{name}.npy", "w", force_zip64=True) as fh:
                np.lib.format.write_array(fh, arr, allow_pickle=False)
            del arr


def read_npz(path: str, names: Sequence[str], *, mmap: bool,
             not_zip: str) -> tuple[dict[str, Any] | None, dict[str, Any], dict[str, np.ndarray]]:
    """The metadata (None without one), the members ``names`` (None where absent)
    and the coordinates (by the metadata's ``paths``) of an .npz that
    :func:`write_npz` wrote; memory-mapped where ``mmap`` and stored uncompressed.

    Raises FileNotFoundError when nothing is at ``path``, and a ModelError
    saying ``not_zip`` when it is no zip file."""
    if not os.path.exists(path):
        raise FileNotFoundError(2, "No such file or directory", path)
    if not zipfile.is_zipfile(path):
        raise ModelError(path, not_zip)
    with zipfile.ZipFile(path) as z:
        members = {os.path.splitext(i.filename)[0]: i for i in z.infolist()}
        if "meta" not in members:
            return None, {}, {}
        meta = json.loads(str(np.load(z.open(members["meta"]), allow_pickle=False)))

        def read(name: str) -> np.ndarray:
            info = members[name]
            if mmap and info.compress_type == zipfile.ZIP_STORED:
                return mmap_member(path, z, info)
            return np.load(z.open(info), allow_pickle=False)

        arrays = {name: read(name) if name in members else None for name in names}
        coords = {p: read(f"coord_{i}") for i, p in enumerate(meta.get("paths", []))}
    return meta, arrays, coords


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

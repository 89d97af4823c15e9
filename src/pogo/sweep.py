"""Parameter studies: grids of runs as labelled xarray datasets, resumable on disk.

A sweep varies any of the robot's parameters and start values over a grid, runs
every point in compiled code (threads on local cores, or tasks on a Dask
cluster) and returns an :class:`xarray.Dataset` with one dimension per varied
quantity. Written to a Zarr store it is saved chunk by chunk as chunks finish,
with a record of which are done, so an interrupted sweep resumes where it
stopped and a lost worker costs only its chunks.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import shutil
import time
from collections.abc import Callable, Iterable, Mapping
from concurrent.futures import FIRST_COMPLETED, ThreadPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from pogo.core import codes
from pogo.core.tableaus import FIXED_STEP_METHODS
from pogo.model import ParameterError, Pogo, State
from pogo.result import Outcome
from pogo.simulate import (
    DEFAULT_DT,
    DEFAULT_INTEGRATOR,
    DEFAULT_RTOL,
    check_settings,
    default_workers,
    run_points,
    summary_outputs,
)

__all__ = [
    "OUTCOME_FLAG_MEANINGS",
    "VARIABLES",
    "SweepInterrupted",
    "SweepSpec",
    "SweepStoreError",
    "parse_values",
    "sweep",
]

VARIABLES: dict[str, tuple[str, str]] = {
    "stiffness": ("N/m", "spring constant k"),
    "leg_length": ("m", "leg length l0"),
    "mass": ("kg", "mass m"),
    "gravity": ("m/s2", "gravitational acceleration g"),
    "x": ("m", "start horizontal position"),
    "xdot": ("m/s", "start horizontal velocity"),
    "y": ("m", "start height"),
    "ydot": ("m/s", "start vertical velocity"),
    "theta": ("rad", "incident leg angle θ_I"),
}
_POINT_ORDER = ("stiffness", "leg_length", "mass", "gravity", "x", "xdot", "y", "ydot", "theta")
OUTCOME_FLAG_MEANINGS = " ".join(o.value for o in sorted(Outcome, key=lambda o: o.code))
OUTPUTS: dict[str, tuple[str, str, str]] = {
    # name: (dtype, units, long name)
    "outcome": ("int8", "1", "how the run ended"),
    "time": ("float64", "s", "time when the run ended (survival time)"),
    "hops": ("int64", "1", "completed stance phases"),
    "distance": ("float64", "m", "x at the end minus x at the start"),
    "energy_error": ("float64", "1", "max relative energy error of the run"),
    "steps": ("int64", "1", "fixed time steps survived (the seed's timesteps alive)"),
}
TARGET_CHUNK_POINTS = 4096
PROGRESS_KEY = "pogo_done_chunks"
SETTINGS_KEY = "pogo_settings"


class SweepStoreError(ValueError):
    """A store that cannot be used for this sweep (other settings, or not a sweep store)."""


class SweepInterrupted(KeyboardInterrupt):
    """A sweep stopped by Ctrl-C; every finished chunk is saved in the store.

    Attributes
    ----------
    done, total : int
        Chunks saved, and chunks in the sweep.
    store : Path or None
    """

    def __init__(self, done: int, total: int, store: Path | None):
        self.done, self.total, self.store = done, total, store
        super().__init__(f"sweep interrupted: {done} of {total} chunks saved")


def parse_values(text: str) -> np.ndarray:
    """Values from ``START:STOP:NUM`` (NUM points, both ends included) or ``V1,V2,...``."""
    text = text.strip()
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ParameterError("vary", text, "START:STOP:NUM or V1,V2,...")
        try:
            start, stop = float(parts[0]), float(parts[1])
            num = int(parts[2])
        except ValueError:
            raise ParameterError("vary", text, "START:STOP:NUM with an integer NUM") from None
        if num < 1:
            raise ParameterError("vary", text, "NUM >= 1 points")
        return np.linspace(start, stop, num)
    try:
        return np.array([float(v) for v in text.split(",") if v.strip()], dtype=float)
    except ValueError:
        raise ParameterError("vary", text, "numbers: START:STOP:NUM or V1,V2,...") from None


def _chunk_shape(shape: tuple[int, ...], target: int) -> tuple[int, ...]:
    """Blocks of about ``target`` points: whole trailing dimensions, then part of one."""
    chunks = [1] * len(shape)
    size = 1
    for axis in range(len(shape) - 1, -1, -1):
        if size * shape[axis] <= target:
            chunks[axis] = shape[axis]
            size *= shape[axis]
        else:
            chunks[axis] = max(1, target // size)
            break
    return tuple(chunks)


@dataclass(frozen=True, eq=False)
class SweepSpec:
    """Everything that defines a sweep: the base robot and state, the grid, the settings."""

    robot: Pogo
    state: State
    vary: tuple[tuple[str, np.ndarray], ...]
    t_max: float
    max_hops: int | None
    integrator: str
    rtol: float
    dt: float
    chunk_points: int = TARGET_CHUNK_POINTS

    @classmethod
    def build(cls, robot: Pogo, state: State, vary: Mapping[str, Iterable[float]],
              t_max: float, max_hops: int | None, integrator: str, rtol: float, dt: float,
              chunk_points: int | None = None) -> SweepSpec:
        if not isinstance(robot, Pogo) or not isinstance(state, State):
            raise TypeError("robot must be a pogo.Pogo and state a pogo.State")
        if not vary:
            raise ParameterError("vary", vary, "at least one quantity to vary")
        axes = []
        for name, values in vary.items():
            if name not in VARIABLES:
                raise ParameterError("vary", name, "one of " + ", ".join(VARIABLES))
            array = np.atleast_1d(np.asarray(values, dtype=float))
            if array.ndim != 1 or array.size == 0:
                raise ParameterError(name, values, "a non-empty 1-D list of values")
            if not np.all(np.isfinite(array)):
                raise ParameterError(name, values, "finite values")
            if np.unique(array).size != array.size:
                raise ParameterError(name, values, "distinct values")
            axes.append((name, array))
        t_max, max_hops, rtol, dt, _ = check_settings(t_max, max_hops, integrator, rtol, dt,
                                                       None)
        target = TARGET_CHUNK_POINTS if chunk_points is None else int(chunk_points)
        if target < 1:
            raise ParameterError("chunk_points", chunk_points, "an integer >= 1")
        return cls(robot, state, tuple(axes), t_max, max_hops, integrator, rtol, dt, target)

    @property
    def dims(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.vary)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(values.size for _, values in self.vary)

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    @property
    def chunks(self) -> tuple[int, ...]:
        return _chunk_shape(self.shape, self.chunk_points)

    @property
    def fixed_step(self) -> bool:
        return self.integrator in FIXED_STEP_METHODS

    @property
    def outputs(self) -> tuple[str, ...]:
        names = tuple(OUTPUTS)
        return names if self.fixed_step else names[:-1]

    def blocks(self) -> list[tuple[slice, ...]]:
        """The grid cut into chunks, in C order of the chunk grid."""
        ranges = [range(0, n, c) for n, c in zip(self.shape, self.chunks, strict=True)]
        return [tuple(slice(start, min(start + c, n)) for start, c, n in
                      zip(starts, self.chunks, self.shape, strict=True))
                for starts in itertools.product(*ranges)]

    def base(self) -> dict[str, float]:
        robot, state = self.robot, self.state
        return {"stiffness": robot.stiffness, "leg_length": robot.leg_length,
                "mass": robot.mass, "gravity": robot.gravity, "x": state.x,
                "xdot": state.xdot, "y": state.y, "ydot": state.ydot, "theta": state.theta}

    def points(self, block: tuple[slice, ...]) -> np.ndarray:
        """Rows ``(k, l0, m, g, x, ẋ, y, ẏ, θ)`` of one block, in C order."""
        grids = np.meshgrid(*(values[s] for (_, values), s in zip(self.vary, block,
                                                                   strict=True)),
                            indexing="ij")
        n = grids[0].size
        base = self.base()
        columns = []
        for name in _POINT_ORDER:
            if name in self.dims:
                columns.append(grids[self.dims.index(name)].ravel())
            else:
                columns.append(np.full(n, base[name]))
        return np.ascontiguousarray(np.stack(columns, axis=1))

    def settings(self) -> dict[str, Any]:
        """A JSON-ready record of everything needed to redo the sweep."""
        from pogo import __version__

        base = self.base()
        return {
            "fixed": {k: v for k, v in base.items() if k not in self.dims},
            "vary": {name: [float(v) for v in values] for name, values in self.vary},
            "t_max": self.t_max,
            "max_hops": self.max_hops,
            "integrator": self.integrator,
            "rtol": None if self.fixed_step else self.rtol,
            "dt": self.dt if self.fixed_step else None,
            "chunks": list(self.chunks),
            "pogo_version": __version__,
        }

    def fingerprint(self) -> str:
        record = self.settings()
        record.pop("pogo_version")
        return hashlib.sha256(json.dumps(record, sort_keys=True).encode()).hexdigest()[:16]


def compute_block(points: np.ndarray, t_max: float, max_hops: int | None, integrator: str,
                  rtol: float, dt: float) -> np.ndarray:
    """Run one block's points on one thread; the kernel summaries.

    A plain function of arrays and numbers, so it can run as a Dask task.
    """
    return run_points(points, t_max, max_hops, integrator, rtol, dt, workers=1,
                      chunk_size=max(1, points.shape[0]))


def _outputs_from_summary(spec: SweepSpec, summary: np.ndarray,
                          shape: tuple[int, ...]) -> dict[str, np.ndarray]:
    values = summary_outputs(summary, shape)
    return {name: values[name] for name in spec.outputs}


def _empty_dataset(spec: SweepSpec, lazy: bool):
    import xarray as xr

    coords = {}
    for name, values in spec.vary:
        units, long_name = VARIABLES[name]
        coords[name] = (name, values, {"units": units, "long_name": long_name})
    data = {}
    for name in spec.outputs:
        dtype, units, long_name = OUTPUTS[name]
        fill = np.nan if dtype == "float64" else (-1 if dtype == "int64" else codes.ERROR)
        if lazy:
            import dask.array as da

            array = da.full(spec.shape, fill, dtype=dtype, chunks=spec.chunks)
        else:
            array = np.full(spec.shape, fill, dtype=dtype)
        attrs = {"units": units, "long_name": long_name}
        if name == "outcome":
            attrs.update(flag_values=np.array([o.code for o in sorted(Outcome,
                                                                       key=lambda o: o.code)],
                                              dtype=np.int8),
                         flag_meanings=OUTCOME_FLAG_MEANINGS)
            attrs.pop("units")
        if name in ("hops", "steps"):
            attrs["comment"] = "-1 where the start is invalid"
        data[name] = (spec.dims, array, attrs)
    dataset = xr.Dataset(data, coords=coords)
    settings = spec.settings()
    dataset.attrs.update(
        title="Pogo parameter sweep",
        source=f"pogo {settings['pogo_version']}",
        integrator=spec.integrator,
        t_max=spec.t_max,
        max_hops=-1 if spec.max_hops is None else spec.max_hops,
        varied=" ".join(spec.dims),
        Conventions="CF-1.8",
        **{f"fixed_{k}": v for k, v in settings["fixed"].items()},
    )
    if spec.fixed_step:
        dataset.attrs["dt"] = spec.dt
    else:
        dataset.attrs["rtol"] = spec.rtol
    dataset.attrs[SETTINGS_KEY] = json.dumps(settings, sort_keys=True)
    dataset.attrs["pogo_fingerprint"] = spec.fingerprint()
    return dataset


class _ZarrStore:
    """A Zarr store being filled chunk by chunk, with a bitmask of the chunks done."""

    def __init__(self, path: Path, spec: SweepSpec):
        import zarr

        self.path = path
        self.spec = spec
        self.n_blocks = len(spec.blocks())
        if path.exists():
            try:
                group = zarr.open_group(str(path), mode="r+")
                attrs = dict(group.attrs)
            except Exception as error:
                raise SweepStoreError(f"{path} exists and is not a pogo sweep store "
                                      f"({error.__class__.__name__})") from None
            if attrs.get("pogo_fingerprint") != spec.fingerprint():
                raise SweepStoreError(_mismatch_message(path, attrs.get(SETTINGS_KEY),
                                                        spec.settings()))
            self.group = group
        else:
            dataset = _empty_dataset(spec, lazy=True)
            encoding = {name: {"chunks": spec.chunks} for name in spec.outputs}
            dataset.to_zarr(str(path), mode="w-", compute=False, encoding=encoding,
                            zarr_format=2, consolidated=True)
            self.group = zarr.open_group(str(path), mode="r+")
            self.group.attrs[PROGRESS_KEY] = _encode_mask(np.zeros(self.n_blocks, bool))
        self.done = _decode_mask(self.group.attrs.get(PROGRESS_KEY, ""), self.n_blocks)

    def write(self, index: int, block: tuple[slice, ...], values: dict[str, np.ndarray]):
        for name, array in values.items():
            self.group[name][block] = array
        self.done[index] = True
        self.group.attrs[PROGRESS_KEY] = _encode_mask(self.done)

    def finish(self):
        import zarr

        self.group.attrs["pogo_complete"] = int(self.done.all())
        zarr.consolidate_metadata(str(self.path))

    def open(self):
        import xarray as xr

        dataset = xr.open_zarr(str(self.path), consolidated=True)
        return dataset[list(self.spec.outputs)]


def _encode_mask(mask: np.ndarray) -> str:
    return np.packbits(mask.astype(np.uint8)).tobytes().hex()


def _decode_mask(text: str, n: int) -> np.ndarray:
    if not text:
        return np.zeros(n, bool)
    bits = np.unpackbits(np.frombuffer(bytes.fromhex(text), dtype=np.uint8))
    return bits[:n].astype(bool)


def _mismatch_message(path: Path, stored: str | None, wanted: dict[str, Any]) -> str:
    if stored is None:
        return f"{path} exists but was not made by a pogo sweep; choose another output"
    old = json.loads(stored)
    differ = sorted(k for k in set(old) | set(wanted)
                    if k != "pogo_version" and old.get(k) != wanted.get(k))
    return (f"{path} holds a sweep made with different settings ({', '.join(differ)}); "
            "it is never mixed with this one: choose another output or delete it")


def _run_local(spec, todo, workers, on_block, saving):
    blocks = spec.blocks()
    if workers > 1 and 0 < len(todo) < 4 * workers:
        # Too few blocks to keep every thread busy to the end: split them across the
        # threads instead (interleaved, so the parts cost alike). In memory they run
        # as one batch; to a store, block by block, each saved as it finishes.
        for group in ([[index] for index in todo] if saving else [todo]):
            points = [spec.points(blocks[index]) for index in group]
            summary = run_points(np.concatenate(points), spec.t_max, spec.max_hops,
                                 spec.integrator, spec.rtol, spec.dt, workers=workers)
            start = 0
            for index, block_points in zip(group, points, strict=True):
                on_block(index, summary[start:start + block_points.shape[0]])
                start += block_points.shape[0]
        return
    if workers == 1:
        for index in todo:
            on_block(index, compute_block(spec.points(blocks[index]), spec.t_max, spec.max_hops,
                                          spec.integrator, spec.rtol, spec.dt))
        return
    pool = ThreadPoolExecutor(max_workers=workers)
    pending = {}
    queue = iter(todo)
    try:
        for index in itertools.islice(queue, 2 * workers):
            pending[pool.submit(compute_block, spec.points(blocks[index]), spec.t_max,
                                spec.max_hops, spec.integrator, spec.rtol, spec.dt)] = index
        while pending:
            finished, _ = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                index = pending.pop(future)
                on_block(index, future.result())
                following = next(queue, None)
                if following is not None:
                    pending[pool.submit(compute_block, spec.points(blocks[following]),
                                        spec.t_max, spec.max_hops, spec.integrator, spec.rtol,
                                        spec.dt)] = following
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


def _run_dask(spec, todo, client, on_block):
    from distributed import as_completed

    blocks = spec.blocks()
    fingerprint = spec.fingerprint()
    futures = {}
    for index in todo:
        future = client.submit(compute_block, spec.points(blocks[index]), spec.t_max,
                               spec.max_hops, spec.integrator, spec.rtol, spec.dt,
                               key=f"pogo-sweep-{fingerprint}-{index}", pure=False, retries=3)
        futures[future] = index
    try:
        for future in as_completed(list(futures)):
            on_block(futures[future], future.result())
    finally:
        client.cancel(list(futures))


def sweep(
    robot: Pogo,
    state: State,
    vary: Mapping[str, Iterable[float]],
    t_max: float = 10.0,
    max_hops: int | None = None,
    *,
    integrator: str = DEFAULT_INTEGRATOR,
    rtol: float = DEFAULT_RTOL,
    dt: float = DEFAULT_DT,
    store: str | Path | None = None,
    workers: int | None = None,
    scheduler: str | None = None,
    dask: bool = False,
    chunk_points: int | None = None,
    progress: Callable[[int, int], None] | None = None,
):
    """Run a grid of simulations and return it as a labelled dataset.

    Parameters
    ----------
    robot, state : Pogo, State
        The base robot and start; quantities in ``vary`` replace theirs.
    vary : mapping of str to array_like
        Quantity name (``stiffness, leg_length, mass, gravity, x, xdot, y, ydot,
        theta``) to its values, in SI units; one dimension each, in this order.
    t_max, max_hops, integrator, rtol, dt
        As for :func:`pogo.simulate`.
    store : str or Path, optional
        ``.zarr``: written chunk by chunk and resumable (run the same call again
        to finish an interrupted sweep); ``.nc``: netCDF (h5netcdf), written at
        the end from a resumable ``.partial.zarr`` beside it. The store must
        not hold a sweep with other settings.
    workers : int, optional
        Local threads (default: all cores), or the number of Dask workers
        started with ``dask=True``.
    scheduler : str, optional
        Address of a running Dask scheduler; chunks run there as tasks.
    dask : bool, optional
        Start a local Dask cluster for the sweep.
    chunk_points : int, optional
        Points per chunk (default 4096): the unit of work, storage and resumption.
    progress : callable, optional
        Called as ``progress(points_done, points_total)`` after each chunk.

    Returns
    -------
    xarray.Dataset
        Dimensions: the varied quantities, with their values as coordinates.
        Variables: ``outcome`` (int8 code; CF ``flag_values``/``flag_meanings``:
        survived, fell_back, tripped, collapsed, invalid, error), ``time`` (s),
        ``hops``, ``distance`` (m), ``energy_error``, and ``steps`` for the
        fixed-step integrators. A point whose start is not a valid run is
        recorded as ``invalid``, never raised. Attributes record the fixed
        parameters, integrator and tolerance, ``t_max`` and the package version.
        Results do not depend on the number of cores or workers, bit for bit.

    Raises
    ------
    ParameterError
        For a bad setting or grid.
    SweepStoreError
        If ``store`` holds a sweep made with other settings.
    SweepInterrupted
        On Ctrl-C, after saving every finished chunk (with a store).

    Examples
    --------
    >>> import numpy as np, pogo
    >>> robot = pogo.Pogo(200, 0.5, 0.3)
    >>> state = pogo.State(x=0, xdot=3.5, y=0.5, ydot=0, theta=1.9)
    >>> ds = pogo.sweep(robot, state, {"theta": np.linspace(1.7, 2.1, 5)}, t_max=2.0)
    >>> ds.hops.values.tolist()
    [1, 1, 12, 3, 2]
    """
    spec = SweepSpec.build(robot, state, vary, t_max, max_hops, integrator, rtol, dt,
                           chunk_points)
    if scheduler is not None and dask:
        raise ParameterError("scheduler", scheduler, "not given together with dask=True")
    n_workers = default_workers() if workers is None else int(workers)
    if n_workers < 1:
        raise ParameterError("workers", workers, "an integer >= 1")
    blocks = spec.blocks()
    sizes = [math.prod(s.stop - s.start for s in block) for block in blocks]

    target = None if store is None else Path(store)
    final_nc = None
    zarr_store = None
    if target is not None:
        suffix = target.suffix.lower()
        if suffix == ".nc":
            final_nc = target
            zarr_path = target.with_name(target.name + ".partial.zarr")
        elif suffix == ".zarr":
            zarr_path = target
        else:
            raise ParameterError("store", str(target), "a path ending in .zarr or .nc")
        if not zarr_path.parent.is_dir():
            raise ParameterError("store", str(target), "a path in an existing folder")
        zarr_store = _ZarrStore(zarr_path, spec)
        todo = [i for i in range(len(blocks)) if not zarr_store.done[i]]
        memory = None
    else:
        todo = list(range(len(blocks)))
        memory = _empty_dataset(spec, lazy=False)

    done_points = sum(sizes) - sum(sizes[i] for i in todo)
    total_points = spec.size
    if progress is not None:
        progress(done_points, total_points)

    def on_block(index: int, summary: np.ndarray) -> None:
        nonlocal done_points
        block = blocks[index]
        shape = tuple(s.stop - s.start for s in block)
        values = _outputs_from_summary(spec, summary, shape)
        if zarr_store is not None:
            zarr_store.write(index, block, values)
        else:
            for name, array in values.items():
                memory[name].values[block] = array
        done_points += sizes[index]
        if progress is not None:
            progress(done_points, total_points)

    started = time.perf_counter()
    try:
        if scheduler is not None or dask:
            _with_dask(spec, todo, scheduler, n_workers if workers is not None else None,
                       on_block)
        else:
            _run_local(spec, todo, n_workers, on_block, zarr_store is not None)
    except KeyboardInterrupt:
        if zarr_store is not None:
            raise SweepInterrupted(int(zarr_store.done.sum()), len(blocks),
                                   zarr_store.path) from None
        raise
    elapsed = time.perf_counter() - started

    if zarr_store is None:
        memory.attrs["compute_seconds"] = elapsed
        return memory
    zarr_store.finish()
    dataset = zarr_store.open()
    if final_nc is None:
        return dataset
    loaded = dataset.load()
    for key in (PROGRESS_KEY, "pogo_complete"):
        loaded.attrs.pop(key, None)
    loaded.to_netcdf(final_nc, engine="h5netcdf")
    dataset.close()
    shutil.rmtree(zarr_store.path)
    return loaded


def prepare_store(robot: Pogo, state: State, vary: Mapping[str, Iterable[float]],
                  store: str | Path, t_max: float = 10.0, max_hops: int | None = None, *,
                  integrator: str = DEFAULT_INTEGRATOR, rtol: float = DEFAULT_RTOL,
                  dt: float = DEFAULT_DT, chunk_points: int | None = None,
                  **_ignored: Any) -> tuple[int, int]:
    """Create or check the store of a sweep before it runs; ``(chunks done, chunks)``.

    Takes the arguments of :func:`sweep`. Raises :class:`SweepStoreError` for a
    store made with other settings, so a caller can refuse before any work.
    """
    spec = SweepSpec.build(robot, state, vary, t_max, max_hops, integrator, rtol, dt,
                           chunk_points)
    target = Path(store)
    if target.suffix.lower() == ".nc":
        target = target.with_name(target.name + ".partial.zarr")
    elif target.suffix.lower() != ".zarr":
        raise ParameterError("store", str(store), "a path ending in .zarr or .nc")
    if not target.parent.is_dir():
        raise ParameterError("store", str(store), "a path in an existing folder")
    zarr_store = _ZarrStore(target, spec)
    return int(zarr_store.done.sum()), zarr_store.n_blocks


def _with_dask(spec, todo, scheduler, workers, on_block):
    from distributed import Client, LocalCluster

    if scheduler is not None:
        with Client(scheduler) as client:
            _run_dask(spec, todo, client, on_block)
        return
    n = workers or default_workers()
    with LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        _run_dask(spec, todo, client, on_block)

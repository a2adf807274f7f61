"""The one study API: :func:`run_study` a study over a grid, get a labelled :class:`xarray.Dataset`."""

from __future__ import annotations

import hashlib
import io
import json
import pathlib

import numpy as np

from gravalign.case import Case
from gravalign.studies._engine import Checkpoint, custom_variants, execute
from gravalign.studies._functions import STUDIES, unit_of
from gravalign.studies._grid import Grid, apply_point, parse_grid
from gravalign.validation import check_choice

FORMAT = "gravalign-study-1"  #: the ``format`` attribute of a study file
BUDGET_SECONDS = 3600.0  #: a sweep estimated beyond this (on this machine, serially) is refused unless forced


def _grid_of(grid) -> Grid:
    if isinstance(grid, Grid):
        return grid
    if isinstance(grid, dict):
        return Grid(tuple(grid.items()))
    if isinstance(grid, (list, tuple)) and all(isinstance(g, str) for g in grid):
        return parse_grid(grid)
    raise ValueError(
        f"grid must be a Grid, a dict name -> values or a list of 'name=values' specs, got {type(grid).__name__}"
    )


def estimate(study: str, grid, base: Case | None = None, **kwargs) -> float:
    """Estimated seconds of a sweep run serially on this machine (the sum of its points' costs).

    Parameters
    ----------
    study : str
        A name of :data:`STUDIES`.
    grid : Grid, dict or list of str
        The grid.
    base : Case, optional
        The case every point starts from (default ``Case()``).
    **kwargs
        The study's keywords.

    Returns
    -------
    float
        s.
    """
    st = STUDIES[check_choice("study", study, tuple(STUDIES))]
    grid, base = _grid_of(grid), Case() if base is None else base
    total = 0.0
    for p in grid.points():
        try:
            case, more = apply_point(base, p)
        except ValueError:
            continue  # refused at run time, recorded, costs nothing
        total += st.cost(case, **{**st.defaults, **kwargs, **more})
    return float(total)


def _fingerprint(study, grid: Grid, base: Case, kwargs) -> str:
    text = json.dumps(
        {"study": study, "grid": grid.as_dict(), "base": base.setup(), "kwargs": kwargs}, sort_keys=True, default=repr
    )
    return hashlib.sha256(text.encode()).hexdigest()


def run_study(
    study: str,
    grid,
    base: Case | None = None,
    executor=None,
    on_error: str = "record",
    progress=None,
    out=None,
    resume: bool = False,
    force: bool = False,
    **kwargs,
):
    """Run ``study`` at every point of ``grid``; a labelled Dataset of the results.

    Parameters
    ----------
    study : {"sigma", "design", "conditioning"}
        The study function (:data:`STUDIES`).
    grid : Grid, dict or list of str
        Named parameters (:data:`PARAMETERS`) and their values, e.g.
        ``{"latitude": [0, 45, 80], "rotation": ["z180:30min", "z180x180:30min"]}`` or
        ``["latitude=0:90:15", "aid=attitude:0.5arcsec,attitude:1arcsec"]``.
    base : Case, optional
        The case every point starts from (default ``Case()``: derived-gradient, 24 h).
    executor : None, "serial", "processes", Executor, dask Client or "tcp://HOST:PORT"
        Where the points run (None: serially, here).  Every engine gives the same bytes.
    on_error : {"record", "raise"}
        A failing point is recorded (its message in ``error``, NaN in the data) or stops the sweep.
    progress : None, True or callable
        None: a progress bar on a terminal or in a notebook; True: always; ``progress(done,
        total)``: yours.
    out : path, optional
        The NetCDF file to write (whole, through a temporary sibling) as points finish and at the
        end.  An existing file is replaced only if it is a study file (its ``format`` attribute).
    resume : bool
        Continue the study in ``out``: its finished points are kept (it must be the same study,
        grid, base case and keywords).
    force : bool
        Run even when the estimate exceeds :data:`BUDGET_SECONDS`.
    **kwargs
        The study's keywords (``target``, ``margin``; ``N``, ``dps``).

    Returns
    -------
    xarray.Dataset
        Dimensions named after the grid's parameters (and ``N`` for the conditioning curve);
        one variable per output, its unit in ``attrs["units"]``; ``error`` (the message of a
        failed point, "" otherwise), ``done``, and ``case`` (each point's full case as JSON,
        :meth:`gravalign.case.Case.from_setup`); the study, grid, base case and keywords in the
        attributes.
    """
    from gravalign.validation import check_flag

    st = STUDIES[check_choice("study", study, tuple(STUDIES))]
    grid = _grid_of(grid)
    base = Case() if base is None else base
    if not isinstance(base, Case):
        raise ValueError(f"base must be a Case (gravalign.case.Case), got {type(base).__name__}")
    on_error = check_choice("on_error", on_error, ("record", "raise"))
    resume, force = check_flag("resume", resume), check_flag("force", force)
    unknown = sorted(set(kwargs) - set(st.defaults))
    if unknown:
        raise ValueError(
            f"{study}: keyword(s) {', '.join(unknown)} not known; allowed: {', '.join(st.defaults) or 'none'}"
        )
    kw = {**st.defaults, **kwargs}
    if out is not None:
        from gravalign.output import check_output_dir

        out = pathlib.Path(out)
        check_output_dir(out.parent if str(out.parent) else ".", "out", file_names=[out.name])
        if out.exists() and not resume and not _is_study_file(out):
            raise ValueError(f"out: {out} exists and is not a study file; it is left as it is")
        if resume and not out.exists():
            raise ValueError(f"resume: {out} does not exist")
    est = estimate(study, grid, base, **kwargs)
    if est > BUDGET_SECONDS and not force:
        raise ValueError(
            f"the sweep of {grid.size} points is estimated at {est:.3g} s on this machine (serially), "
            f"over the {BUDGET_SECONDS:g}-s budget: run it with force=True (--force), on more workers, "
            f"or on a smaller grid"
        )
    fp = _fingerprint(study, grid, base, kw)
    points = grid.points()
    results = {}
    if resume:
        results = _done_points(out, fp, grid)
    variants = custom_variants(base, grid)
    jobs = [(i, (study, base, p, kw, variants)) for i, p in enumerate(points) if i not in results]

    def write(res):
        if out is not None:
            save(_dataset(st, grid, base, kw, points, {**results, **res}, fp), out)

    new = execute(jobs, executor, on_error, progress, Checkpoint(write if out is not None else None), label=study)
    results.update(new)
    ds = _dataset(st, grid, base, kw, points, results, fp)
    if out is not None:
        save(ds, out)
    return ds


def _dataset(st, grid: Grid, base: Case, kw, points, results: dict, fp: str):
    """The Dataset of the results so far (points not run: done = 0, NaN)."""
    import xarray as xr

    shape = grid.shape
    n = len(points)
    outs = {}  # name -> kind ("f", "s", or ("a", dim, coords))
    for i in sorted(results):
        status, val = results[i]
        if status != "ok":
            continue
        for k, v in val.items():
            if k in outs:
                continue
            if isinstance(v, str):
                outs[k] = ("s",)
            elif np.ndim(v) == 1:
                dim, coord = st.extra_dims.get(k, (f"{k}_index", None))
                outs[k] = ("a", dim, np.asarray(coord(kw["N"]) if coord else np.arange(len(v))))
            else:
                outs[k] = ("f",)
    data = {}
    for k in sorted(outs):
        kind = outs[k]
        if kind[0] == "s":
            arr = np.full(n, "", dtype=object)
        elif kind[0] == "f":
            arr = np.full(n, np.nan)
        else:
            arr = np.full((n, len(kind[2])), np.nan)
        for i, (status, val) in results.items():
            if status == "ok" and k in val:
                arr[i] = val[k]
        dims = grid.names if kind[0] != "a" else grid.names + (kind[1],)
        data[k] = (dims, arr.reshape(shape + arr.shape[1:]), {"units": unit_of(st, k)})
    err = np.full(n, "", dtype=object)
    done = np.zeros(n, dtype=np.int8)
    cases = np.full(n, "", dtype=object)
    for i, p in enumerate(points):
        if i in results:
            done[i] = 1
            if results[i][0] == "error":
                err[i] = results[i][1]
        try:
            cases[i] = json.dumps(apply_point(base, p)[0].setup(), sort_keys=True)
        except ValueError as exc:
            cases[i] = json.dumps({"refused": str(exc)})
    data["error"] = (grid.names, err.reshape(shape), {"units": "", "long_name": "message of a failed point"})
    data["done"] = (grid.names, done.reshape(shape), {"units": "1", "long_name": "point computed"})
    data["case"] = (grid.names, cases.reshape(shape), {"units": "", "long_name": "the point's full case (JSON)"})
    coords = {
        name: (
            name,
            np.asarray(vals, dtype=object if isinstance(vals[0], str) else float),
            {"units": _param_unit(name)},
        )
        for name, vals in grid.axes
    }
    for kind in outs.values():
        if kind[0] == "a":
            coords[kind[1]] = (kind[1], kind[2])
    from gravalign import __version__

    attrs = {
        "format": FORMAT,
        "study": st.name,
        "description": st.description,
        "grid": json.dumps(grid.as_dict()),
        "base_case": json.dumps(base.setup(), sort_keys=True),
        "keywords": json.dumps(kw, sort_keys=True, default=repr),
        "fingerprint": fp,
        "gravalign_version": __version__,
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _param_unit(name: str) -> str:
    from gravalign.studies._grid import PARAMETERS

    return PARAMETERS[name][1]


def _local_io():
    """A context in which xarray reads and writes in this process: with a Dask client alive,
    xarray would take a cluster-wide lock for an in-memory file (and fail).
    """
    import contextlib
    import sys

    if "dask" in sys.modules:
        import dask

        return dask.config.set(scheduler="synchronous")
    return contextlib.nullcontext()


def save(ds, path) -> pathlib.Path:
    """Write a study Dataset to NetCDF (h5netcdf), whole or not at all (byte-identical for the
    same results: no time stamp, no engine in it).
    """
    from gravalign.output import atomic_write_bytes

    with _local_io():
        data = bytes(_to_strings(ds).to_netcdf(engine="h5netcdf"))
    return atomic_write_bytes(path, data)


def _to_strings(ds):
    """Object (string) arrays as fixed unicode, so that NetCDF writes them the same every time."""
    ds = ds.copy()
    for k, v in list(ds.variables.items()):
        if v.dtype == object:
            ds[k] = v.astype(str)
    return ds


def _is_study_file(path) -> bool:
    try:
        return open_study(path).attrs.get("format") == FORMAT
    except (OSError, ValueError):
        return False


def open_study(path):
    """A study file read back (:func:`!xarray.load_dataset`, fully in memory; NetCDF holds data
    only, nothing in it is executed).
    """
    import xarray as xr

    try:
        data = pathlib.Path(path).read_bytes()
        with _local_io():
            return xr.load_dataset(io.BytesIO(data), engine="h5netcdf")
    except OSError:
        raise
    except Exception as exc:
        raise ValueError(f"{path}: not a readable study file ({type(exc).__name__}: {str(exc)[:100]})") from None


def _done_points(out, fp: str, grid: Grid) -> dict:
    ds = open_study(out)
    if ds.attrs.get("format") != FORMAT or ds.attrs.get("fingerprint") != fp:
        raise ValueError(
            f"resume: {out} is a study of another study, grid, base case or keywords; run it anew with another out"
        )
    flat = {k: ds[k].values.reshape(-1, *ds[k].shape[len(grid.names) :]) for k in ds.data_vars}
    done = flat["done"]
    results = {}
    skip = {"error", "done", "case"}
    for i in range(grid.size):
        if not done[i]:
            continue
        if flat["error"][i]:
            results[i] = ("error", str(flat["error"][i]))
            continue
        val = {}
        for k, arr in flat.items():
            if k in skip:
                continue
            v = arr[i]
            if arr.dtype.kind in "US":
                val[k] = str(v)
            elif np.ndim(v) == 1:
                val[k] = np.asarray(v, float)
            else:
                val[k] = float(v)
        results[i] = ("ok", val)
    return results


def point_case(ds, **selection) -> Case:
    """The full case of one point of a study Dataset (:meth:`gravalign.case.Case.from_setup`).

    Parameters
    ----------
    ds : xarray.Dataset
        From :func:`run_study` or :func:`open_study`.
    **selection
        One value per grid parameter.

    Returns
    -------
    Case
    """
    rec = json.loads(str(ds["case"].sel(**selection).item()))
    if "refused" in rec:
        raise ValueError(f"that point was refused: {rec['refused']}")
    return Case.from_setup(rec)

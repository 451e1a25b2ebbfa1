"""Run outputs as docs/case-format.md defines them, written as the run goes.

Every completed chunk is a file of its own under ``DIR/chunks/`` (written to a temporary name,
then renamed, so a killed run leaves every completed chunk readable); each chunk also holds the
kernel state at its end, so a stopped run can be resumed from the last one.  ``join`` streams the
chunks into ``DIR/series.npz`` (or ``series.nc``) one at a time, so memory stays bounded whatever
the duration.
"""

from __future__ import annotations

import functools
import hashlib
import io
import json
import math
import os
import struct
import uuid
import warnings
import zipfile
from pathlib import Path
from typing import Iterator, Optional, Sequence

import numpy as np

from .. import _core
from ..errors import CaseError, RunIOError
from .lock import LOCK_NAME

__all__ = ["RunDirectory", "RunRecoveryWarning", "load_series", "make_output_folder"]

MANIFEST = "manifest.json"

CHUNK_GLOB = "chunk_*.npz"

#: Written into every output folder railcyc creates, so that outputs inside a git clone stay
#: out of version control wherever they are written.
GITIGNORE = "# railcyc output: not for version control\n*\n"


def make_output_folder(path) -> Path:
    """Create an output folder (parents too) and mark it ignored by git.

    The ``.gitignore`` (``*``) is written into a folder railcyc creates or finds empty; a folder
    that already holds other files, or a ``.gitignore`` of its own, is left as it is.
    """
    path = Path(path)
    # the lock of the writer (taken before anything else is written) does not count
    fresh = not path.exists() or all(p.name == LOCK_NAME for p in path.iterdir())
    path.mkdir(parents=True, exist_ok=True)
    if fresh:
        tmp = path / ".gitignore.tmp"
        tmp.write_text(GITIGNORE)
        os.replace(tmp, path / ".gitignore")
    return path


class RunRecoveryWarning(UserWarning):
    """Damaged, missing or foreign chunks were set aside; the run continues from the last good
    one (the message says which chunk, why, and how much simulated time is redone)."""


class RunDirectory:
    """The folder of one run: chunks, the joined series, summary.json and case.toml.

    Every chunk has an entry in ``DIR/chunks/manifest.json`` (its size, SHA-256, the steps it
    ends at, the run it belongs to), written to a temporary name and renamed right after the
    chunk itself, so chunk and entry appear together.  ``recover`` checks every chunk against it.
    """

    def __init__(self, path) -> None:
        self.path = Path(path)
        self.chunks = self.path / "chunks"
        self._manifest: Optional[dict] = None

    def create(self, case_name: Optional[str] = None) -> None:
        if self.chunks.exists() and any(self.chunks.glob(CHUNK_GLOB)):
            raise CaseError(
                f"--out {str(self.path)!r} already holds a run: use "
                "'railcyc resume' to continue it, or choose another folder"
            )
        make_output_folder(self.path)
        self.chunks.mkdir(parents=True, exist_ok=True)
        self._manifest = {"format": 1, "run_id": uuid.uuid4().hex, "chunks": []}
        if case_name is not None:
            self._manifest["case_name"] = str(case_name)
        self._write_manifest(self._manifest)

    def case_name(self) -> Optional[str]:
        """The name the run was started with (the case file, or the preset), if it was given."""
        try:
            return self.manifest().get("case_name")
        except (OSError, ValueError, AttributeError):
            return None

    # chunks -------------------------------------------------------------------------------
    def chunk_files(self) -> list[Path]:
        return sorted(self.chunks.glob(CHUNK_GLOB))

    @property
    def manifest_path(self) -> Path:
        return self.chunks / MANIFEST

    def manifest(self) -> dict:
        """The chunk manifest (read once; rebuilt from the chunks by ``recover`` if absent)."""
        if self._manifest is None:
            self._manifest = json.loads(self.manifest_path.read_text())
        return self._manifest

    def _write_manifest(self, manifest: dict) -> None:
        tmp = self.chunks / f".{MANIFEST}.tmp"
        _write_synced(tmp, (json.dumps(manifest, indent=0) + "\n").encode())
        os.replace(tmp, self.manifest_path)

    def write_chunk(self, index: int, channels: dict, checkpoint: dict) -> Path:
        """Write one chunk and its manifest entry: channels plus the state to resume from.

        Both go to temporary names first; the chunk is renamed, then the manifest.  A failure
        while writing (a full disk) removes the temporary files and leaves every earlier chunk
        and the manifest as they were.
        """
        manifest = self.manifest()
        if index != len(manifest["chunks"]):
            raise RuntimeError(
                f"chunk {index} written after {len(manifest['chunks'])} chunks (internal)"
            )
        final = self.chunks / f"chunk_{index:06d}.npz"
        tmp = self.chunks / f".chunk_{index:06d}.tmp.npz"
        tmp_manifest = self.chunks / f".{MANIFEST}.tmp"
        payload = {f"series/{k}": v for k, v in channels.items()}
        payload.update({f"checkpoint/{k}": np.asarray(v) for k, v in checkpoint.items()})
        payload["meta/run_id"] = np.asarray(manifest["run_id"])
        payload["meta/index"] = np.asarray(index)
        times = channels.get("time_s")
        entry = {
            "file": final.name,
            "bytes": 0,
            "sha256": "",
            "steps_done": int(checkpoint["steps_done"]),
            "time_step_s": float(checkpoint["time_step_s"]),
            "records": int(times.shape[0]) if times is not None else 0,
        }
        try:
            # built in memory (a chunk is a few MB at most) so that it is hashed as it is
            # written, not read back
            buffer = io.BytesIO()
            np.savez(buffer, **payload)
            data = buffer.getbuffer()
            entry["bytes"] = data.nbytes
            entry["sha256"] = hashlib.sha256(data).hexdigest()
            _write_synced(tmp, data)
            updated = dict(manifest, chunks=manifest["chunks"] + [entry])
            _write_synced(tmp_manifest, (json.dumps(updated, indent=0) + "\n").encode())
            os.replace(tmp, final)
            os.replace(tmp_manifest, self.manifest_path)
        except OSError as e:
            for leftover in (tmp, tmp_manifest):
                try:
                    leftover.unlink()
                except OSError:
                    pass
            raise RunIOError.from_os_error(f"cannot write chunk {final.name}", e) from None
        self._manifest = updated
        _fsync_dir(self.chunks)
        return final

    def last_checkpoint(self) -> dict:
        files = self.chunk_files()
        if not files:
            raise CaseError(f"{str(self.path)!r} holds no completed chunk to resume from")
        with np.load(files[-1]) as data:
            return {k.split("/", 1)[1]: data[k] for k in data.files if k.startswith("checkpoint/")}

    def iter_chunks(self, names: Optional[Sequence[str]] = None) -> Iterator[dict]:
        """The series of each chunk in turn: every channel, or only those in ``names`` (the
        others are not read)."""
        for f in self.chunk_files():
            with np.load(f) as data:
                keys = (
                    [k for k in data.files if k.startswith("series/")]
                    if names is None
                    else [f"series/{name}" for name in names]
                )
                yield {k.split("/", 1)[1]: data[k] for k in keys}

    # checks and recovery ------------------------------------------------------------------
    def check_chunks(self) -> Optional[dict]:
        """The first bad chunk as ``{"index", "file", "reason"}``, or None if all are good.

        Chunk ``i`` is good when ``chunk_{i:06d}.npz`` exists, has a manifest entry, and its
        size and SHA-256 match the entry.  Without a manifest (or with an unreadable one) each
        chunk must at least read back whole.
        """
        files = {p.name: p for p in self.chunk_files()}
        try:
            entries = self.manifest()["chunks"]
        except (OSError, ValueError, KeyError, TypeError):
            return self._check_readable(files)
        count = max(len(entries), len(files))
        for i in range(count):
            name = f"chunk_{i:06d}.npz"
            entry = entries[i] if i < len(entries) else None
            path = files.get(name)
            if path is None:
                later = [n for n in files if n > name]
                if entry is None and not later:
                    return None
                return {"index": i, "file": name, "reason": "missing"}
            if entry is None:
                return {
                    "index": i,
                    "file": name,
                    "reason": "not in the manifest (the run stopped while writing it?)",
                }
            reason = self._chunk_fault(path, entry)
            if reason:
                return {"index": i, "file": name, "reason": reason}
        return None

    def _chunk_fault(self, path: Path, entry: dict) -> str:
        size = path.stat().st_size
        if size == entry["bytes"] and _sha256(path) == entry["sha256"]:
            return ""
        with open(path, "rb") as f:
            if not f.read(1 << 16).strip(b"\0"):
                return "zeroed (its bytes are zeros; the checksum does not match)"
        other = _chunk_run_id(path)
        this = self.manifest()["run_id"]
        if other is not None and other != this:
            return f"from another run (run id {other[:8]}, this run is {this[:8]})"
        if size < entry["bytes"]:
            return f"truncated ({size} bytes, the manifest says {entry['bytes']})"
        if size != entry["bytes"]:
            return f"the wrong size ({size} bytes, the manifest says {entry['bytes']})"
        return "damaged (its SHA-256 checksum does not match the manifest)"

    def _check_readable(self, files: dict) -> Optional[dict]:
        for i, name in enumerate(sorted(files)):
            if name != f"chunk_{i:06d}.npz":
                return {"index": i, "file": f"chunk_{i:06d}.npz", "reason": "missing"}
            try:
                with open(files[name], "rb") as f, np.load(f) as data:
                    for k in data.files:
                        data[k]  # reading checks each member's CRC
            except Exception as e:  # noqa: BLE001 - any failure to read is a damaged chunk
                return {"index": i, "file": name, "reason": f"unreadable ({type(e).__name__})"}
        return None

    def recover(self) -> Optional[dict]:
        """Check every chunk; set the first bad one and every later one aside.

        The chunks set aside are moved (never deleted) into ``DIR/chunks/set_aside_NNN/`` with a
        ``reason.txt``; the manifest keeps the good ones.  Returns None when every chunk is good,
        else ``{"file", "reason", "set_aside", "folder", "redo_steps", "redo_s", "message"}``
        and warns with the message (``RunRecoveryWarning``).
        """
        problem = self.check_chunks()
        manifest_ok = self._manifest_readable()
        if problem is None:
            if not manifest_ok:
                self._rebuild_manifest(len(self.chunk_files()))
            return None
        first = problem["index"]
        entries = self.manifest()["chunks"] if manifest_ok else []
        later = [p for p in self.chunk_files() if int(p.stem.split("_")[1]) >= first]
        folder = self._next_set_aside_folder()
        folder.mkdir(parents=True)
        moved = []
        for p in later:
            os.replace(p, folder / p.name)
            moved.append(p.name)
        good_steps = int(entries[first - 1]["steps_done"]) if 0 < first <= len(entries) else 0
        # how far the set-aside chunks had got: their manifest entries, or a readable chunk of
        # this run that has no entry (a run stopped between writing the chunk and its entry)
        ends = [(int(e["steps_done"]), float(e["time_step_s"])) for e in entries[first:]]
        run_id = self.manifest()["run_id"] if manifest_ok else None
        for name in moved:
            ends += _chunk_end(folder / name, run_id)
        redo_steps, step_s = 0, None
        if ends:
            last = max(ends)
            redo_steps, step_s = max(last[0] - good_steps, 0), last[1]
        redo_s = redo_steps * step_s if step_s else 0.0
        start_s = good_steps * (step_s or 0.0)
        later_count = len(moved) - (1 if problem["file"] in moved else 0)
        message = (
            f"{self.path / 'chunks' / problem['file']} is {problem['reason']}: it and "
            f"{later_count} later chunk{'s' if later_count != 1 else ''} are set aside in "
            f"{folder} (nothing deleted); the run continues from the last good chunk"
            + (f" at t = {start_s:.6g} s" if step_s else "")
            + f", redoing {redo_s:.6g} s of simulated time"
        )
        (folder / "reason.txt").write_text(message + "\n")
        if manifest_ok:
            self._manifest = dict(self.manifest(), chunks=entries[:first])
            self._write_manifest(self._manifest)
        else:
            self._rebuild_manifest(first)
        warnings.warn(message, RunRecoveryWarning, stacklevel=2)
        return {
            "file": problem["file"],
            "reason": problem["reason"],
            "set_aside": moved,
            "folder": str(folder),
            "redo_steps": redo_steps,
            "redo_s": redo_s,
            "message": message,
        }

    def _manifest_readable(self) -> bool:
        try:
            m = self.manifest()
            return isinstance(m.get("chunks"), list) and isinstance(m.get("run_id"), str)
        except (OSError, ValueError, AttributeError):
            self._manifest = None
            return False

    def _rebuild_manifest(self, count: int) -> None:
        """A manifest for chunks 0..count-1 that read back whole (an older or damaged one)."""
        entries, run_id = [], None
        for i in range(count):
            path = self.chunks / f"chunk_{i:06d}.npz"
            run_id = run_id or _chunk_run_id(path)
            with np.load(path) as data:
                steps = int(data["checkpoint/steps_done"])
                step_s = float(data["checkpoint/time_step_s"])
                records = int(data["series/time_s"].shape[0])
            entries.append(
                {
                    "file": path.name,
                    "bytes": path.stat().st_size,
                    "sha256": _sha256(path),
                    "steps_done": steps,
                    "time_step_s": step_s,
                    "records": records,
                }
            )
        self._manifest = {"format": 1, "run_id": run_id or uuid.uuid4().hex, "chunks": entries}
        self._write_manifest(self._manifest)

    def _next_set_aside_folder(self) -> Path:
        k = 1
        while (self.chunks / f"set_aside_{k:03d}").exists():
            k += 1
        return self.chunks / f"set_aside_{k:03d}"

    # joined files -------------------------------------------------------------------------
    def join(
        self,
        fmt: str = "npz",
        case: Optional[dict] = None,
        checked: bool = False,
        empty: Optional[dict] = None,
    ) -> Path:
        """Check every chunk (``recover``), then stream them into one series file; returns its
        path.

        ``case`` (the resolved case) labels the netCDF file: its global attributes and the
        coordinates of the sleeper and section dimensions.  ``checked``: the caller has just
        run ``recover`` itself, so the chunks are not hashed a second time.  ``empty``: the
        channels (arrays of no record) to write when the folder holds no chunk."""
        if not checked:
            self.recover()
        shapes, dtypes, total = {}, {}, 0
        members: dict = {}
        if not self.chunk_files() and empty is not None:
            for k, v in empty.items():
                shapes[k], dtypes[k] = np.asarray(v).shape[1:], np.asarray(v).dtype
        for path in self.chunk_files():  # the array headers only, not the data
            members[path] = _series_members(path)
            total += members[path]["time_s"][0][0]
            for k, (shape, dtype, _) in members[path].items():
                shapes[k], dtypes[k] = shape[1:], dtype
        if fmt == "netcdf":
            return self._join_netcdf(shapes, total, case)
        target = self.path / "series.npz"
        tmp = self.path / ".series.tmp.npz"
        with zipfile.ZipFile(tmp, "w", allowZip64=True) as archive:
            for name in shapes:
                with archive.open(f"{name}.npy", "w", force_zip64=True) as f:
                    header = {
                        "descr": np.lib.format.dtype_to_descr(dtypes[name]),
                        "fortran_order": False,
                        "shape": (total, *shapes[name]),
                    }
                    np.lib.format.write_array_header_2_0(f, header)
                    for path, chunk in members.items():
                        f.write(_array_bytes(path, name, chunk[name]))
        os.replace(tmp, target)
        return target

    def _join_netcdf(self, shapes: dict, total: int, case: Optional[dict]) -> Path:
        """series.nc after the CF conventions: time as the coordinate dimension, the shared
        dimensions wheel, sleeper, section and rail with coordinate variables, units and
        long_name on every variable, the resolved case as a global attribute."""
        from scipy.io import netcdf_file

        target = self.path / "series.nc"
        tmp = self.path / ".series.tmp.nc"
        layout = netcdf_layout(shapes, case)
        with netcdf_file(tmp, "w", version=2) as nc:
            for key, value in layout["attributes"].items():
                setattr(nc, key, value)
            nc.createDimension("time", total)
            for dim, (values, attrs) in layout["coordinates"].items():
                nc.createDimension(dim, len(values))
                _variable(nc, dim, (dim,), np.asarray(values), attrs)
            for name, (values, dims, attrs) in layout["auxiliary"].items():
                _variable(nc, name, dims, np.asarray(values), attrs)
            series = {}
            for name, (out_name, dims, attrs) in layout["channels"].items():
                series[name] = _variable(nc, out_name, dims, None, attrs)
            start = 0
            for chunk in self.iter_chunks():
                n = chunk["time_s"].shape[0]
                for name, var in series.items():
                    var[start : start + n] = chunk[name]
                start += n
        os.replace(tmp, target)
        return target

    def write_json(self, name: str, content: dict) -> None:
        tmp = self.path / f".{name}.tmp"
        tmp.write_text(json.dumps(content, indent=1, default=_jsonable) + "\n")
        os.replace(tmp, self.path / name)


#: Every channel of docs/case-format.md: (long_name, CF units) for its values.
CHANNEL_LABELS = {
    "time_s": ("simulated time", "s"),
    "contact_position_m": ("position of the wheel's contact on the ring", "m"),
    "normal_force_n": ("normal contact force on the wheel", "N"),
    "longitudinal_force_n": ("longitudinal creep force on the wheel", "N"),
    "lateral_force_n": ("lateral creep force on the wheel", "N"),
    "spin_moment_n_m": ("spin creep moment on the wheel", "N m"),
    "rail_displacement_at_contact_m": ("vertical rail displacement under the wheel", "m"),
    "wheel_displacement_m": ("vertical wheel displacement", "m"),
    "contact_on_rail_m": ("lateral place of the contact on the rail head (y from its centre)", "m"),
    "contact_on_wheel_m": ("lateral place of the contact on the wheel (y from taping line)", "m"),
    "contact_angle_rad": ("contact angle (positive where the rail rises to the field side)", "rad"),
    "rolling_radius_m": ("rolling radius at the contact", "m"),
    "track_lateral_force_n": ("lateral contact force Y on the wheel along the track's y", "N"),
    "track_vertical_force_n": ("vertical contact force Q on the wheel", "N"),
    "y_over_q": ("ratio Y/Q of the track forces (0 without contact)", "1"),
    "wear_number_n": ("wear number T gamma: frictional work of the creep forces per metre", "N"),
    "second_normal_force_n": ("normal force of the wheel's second patch (0: none)", "N"),
    "second_contact_on_rail_m": ("lateral place of the second contact on the rail (0: none)", "m"),
    "second_contact_angle_rad": ("contact angle of the second contact (0: none)", "rad"),
    "sleeper_moment_n_m": ("bending moment in the sleeper", "N m"),
    "ballast_force_n": ("total ballast force under the sleeper (compressive positive)", "N"),
    "pad_force_n": ("vertical pad force (compressive positive)", "N"),
    "rail_moment_n_m": ("vertical bending moment of the rail (sagging positive)", "N m"),
    "rail_foot_stress_pa": ("bending stress at the rail foot (tension positive)", "Pa"),
    "rail_head_stress_pa": ("bending stress at the rail head (tension positive)", "Pa"),
    "ballast_pressure_pa": (
        "mean sleeper-ballast pressure: ballast force over the bearing area",
        "Pa",
    ),
}

#: The vehicle channels of ``output.vehicle``: name suffix, what it is, CF units.
_VEHICLE_SUFFIXES = (
    ("_acceleration_m_per_s2", "acceleration of the vehicle coordinate", "m s-2"),
    ("_acceleration_rad_per_s2", "angular acceleration of the vehicle coordinate", "rad s-2"),
    ("_m", "vehicle coordinate", "m"),
    ("_rad", "vehicle coordinate", "rad"),
)


def vehicle_channel(name: str) -> Optional[tuple]:
    """``(coordinate, long_name, CF units)`` of a vehicle channel name (``car_body_bounce_m``,
    ``car_body_pitch_acceleration_rad_per_s2``), or None for a channel of another kind."""
    if name in CHANNEL_LABELS:
        return None
    for suffix, what, units in _VEHICLE_SUFFIXES:
        if name.endswith(suffix) and len(name) > len(suffix):
            coordinate = name[: -len(suffix)]
            return coordinate, f"{what} {coordinate}", units
    return None


def channel_label(name: str) -> tuple:
    """``(long_name, CF units)`` of any channel, every kind of docs/case-format.md."""
    if name in CHANNEL_LABELS:
        return CHANNEL_LABELS[name]
    vehicle = vehicle_channel(name)
    if vehicle is not None:
        return vehicle[1], vehicle[2]
    return name.replace("_", " "), "1"


#: What the wheel index counts (docs/model.md section 6).
WHEEL_INDEX_LONG_NAME = (
    "wheel index: wheelset by wheelset from the leading one, on two rails the left wheel "
    "(rail 0) before the right"
)

#: The rail bending channels of ``output.rail_bending``: (time, rail section, rail).
_RAIL_BENDING = ("rail_moment_n_m", "rail_foot_stress_pa", "rail_head_stress_pa")


def rail_coordinate(n_rails: int) -> tuple:
    """The ``rail`` coordinate of series.nc: its values and attributes."""
    return (
        list(range(n_rails)),
        {"long_name": "rail index, 0 left, 1 right (in the direction of travel)", "units": "1"},
    )


#: Per-wheel channels: every kernel record except time, in the kernel's order.
_PER_WHEEL = (*_core.wheel_channels(), "y_over_q")


def netcdf_layout(shapes: dict, case: Optional[dict]) -> dict:
    """Names, dimensions and labels of series.nc for channels of these per-record shapes."""
    from .. import __version__

    case = case or {}
    output = case.get("output", {})
    coordinates: dict = {}
    auxiliary: dict = {}
    channels: dict = {}

    def sleeper_dim(key: str, n: int) -> str:
        indices = [int(j) for j in output.get(key, range(n))]
        # ballast and pad forces share one sleeper dimension when they name the same sleepers
        for dim in ("sleeper", f"sleeper_{key}"):
            if dim not in coordinates:
                coordinates[dim] = (indices, {"long_name": "sleeper index", "units": "1"})
                return dim
            if list(coordinates[dim][0]) == indices:
                return dim
        raise AssertionError("unreachable: two sleeper dimensions always suffice")

    for name, shape in shapes.items():
        long_name, units = channel_label(name)
        attrs = {"long_name": long_name, "units": units}
        if name == "time_s":
            coordinates["time"] = None  # written from the chunks, as a channel
            channels[name] = ("time", ("time",), {**attrs, "standard_name": "time", "axis": "T"})
        elif name in _PER_WHEEL:
            coordinates.setdefault(
                "wheel",
                (list(range(shape[0])), {"long_name": WHEEL_INDEX_LONG_NAME, "units": "1"}),
            )
            channels[name] = (name, ("time", "wheel"), attrs)
        elif name == "sleeper_moment_n_m":
            pairs = output.get("sleeper_moment") or [[-1, float("nan")]] * shape[0]
            coordinates["section"] = (
                list(range(shape[0])),
                {"long_name": "index of the sleeper section with a moment channel", "units": "1"},
            )
            auxiliary["section_sleeper"] = (
                [int(p[0]) for p in pairs],
                ("section",),
                {"long_name": "sleeper of the section", "units": "1"},
            )
            auxiliary["section_position_m"] = (
                [float(p[1]) for p in pairs],
                ("section",),
                {"long_name": "section position along the sleeper from its centre", "units": "m"},
            )
            attrs["coordinates"] = "section_sleeper section_position_m"
            channels[name] = (name, ("time", "section"), attrs)
        elif name in ("ballast_force_n", "ballast_pressure_pa"):
            channels[name] = (name, ("time", sleeper_dim("ballast_force", shape[0])), attrs)
        elif name == "pad_force_n":
            dim = sleeper_dim("pad_force", shape[0])
            coordinates.setdefault("rail", rail_coordinate(shape[1]))
            channels[name] = (name, ("time", dim, "rail"), attrs)
        elif name in _RAIL_BENDING:
            sleepers = [int(j) for j in output.get("rail_bending", [])]
            bay = float(case.get("track", {}).get("bay_length_m", float("nan")))
            sections = [(j, x) for j in sleepers for x in ((j + 0.5) * bay, (j + 1.0) * bay)]
            if len(sections) != shape[0]:  # a folder whose case does not say
                sections = [(-1, float("nan"))] * shape[0]
            coordinates["rail_section"] = (
                list(range(shape[0])),
                {
                    "long_name": "index of the rail section: over a sleeper's seat, then the "
                    "mid-span after it",
                    "units": "1",
                },
            )
            auxiliary["rail_section_sleeper"] = (
                [j for j, _ in sections],
                ("rail_section",),
                {"long_name": "sleeper of the rail section", "units": "1"},
            )
            auxiliary["rail_section_position_m"] = (
                [x for _, x in sections],
                ("rail_section",),
                {"long_name": "rail section position along the ring", "units": "m"},
            )
            coordinates.setdefault("rail", rail_coordinate(shape[1]))
            attrs["coordinates"] = "rail_section_sleeper rail_section_position_m"
            channels[name] = (name, ("time", "rail_section", "rail"), attrs)
        else:  # a channel without a declared layout: its own dimensions
            dims = ["time"]
            for axis, size in enumerate(shape):
                dim = f"{name}_dim{axis}"
                coordinates[dim] = (
                    list(range(size)),
                    {"long_name": f"{name} axis {axis}", "units": "1"},
                )
                dims.append(dim)
            channels[name] = (name, tuple(dims), attrs)
    del coordinates["time"]
    attributes = {
        "title": "railcyc run: a railway vehicle on a cyclic ballasted track",
        "Conventions": "CF-1.8",
        "source": f"railcyc {__version__}",
        "software_version": __version__,
        "references": "L. Baeza and H. Ouyang, Journal of Sound and Vibration 330 (2011) 75-86",
    }
    if case:
        import tomli_w

        attributes["case_toml"] = tomli_w.dumps(case)
    return {
        "attributes": attributes,
        "coordinates": coordinates,
        "auxiliary": auxiliary,
        "channels": channels,
    }


def _variable(nc, name: str, dims: tuple, values, attrs: dict):
    kind = "i" if values is not None and np.asarray(values).dtype.kind in "iu" else "d"
    var = nc.createVariable(name, kind, dims)
    for key, value in attrs.items():
        setattr(var, key, value)
    if values is not None:
        var[:] = values.astype(np.int32 if kind == "i" else float)
    return var


def _series_members(path: Path) -> dict:
    """``{channel: (shape, dtype, where)}`` of a chunk's series, from the zip directory and the
    array headers alone.  ``where`` is ``(offset, nbytes)`` of the array's bytes in the file
    when they are stored as they are (uncompressed, C order, as ``np.savez`` writes them), so
    that the join copies them without parsing the chunk again; else None."""
    out = {}
    with open(path, "rb") as raw, zipfile.ZipFile(raw) as archive:
        for info in archive.infolist():
            name = info.filename
            if not (name.startswith("series/") and name.endswith(".npy")):
                continue
            with archive.open(info) as f:
                head = f.read(10)  # the magic string, the version, the header's length
                size = 2 if head[6:7] == b"\x01" else 4
                head += f.read(size - 2)
                head += f.read(int.from_bytes(head[8 : 8 + size], "little"))
                header_bytes = len(head)
                parsed = _npy_header(head)
                if parsed is None:  # a format numpy writes only for unusual dtypes
                    f.seek(0)
                    array = np.lib.format.read_array(f)
                    parsed = (array.shape, True, array.dtype)  # read as an array in the join
                shape, fortran, dtype = parsed
            where = None
            nbytes = info.file_size - header_bytes
            if (
                not fortran
                and info.compress_type == zipfile.ZIP_STORED
                and not dtype.hasobject
                and nbytes == math.prod(shape) * dtype.itemsize
            ):
                # the local file header: 30 bytes, then the name and the extra field, whose
                # lengths are its last two 16-bit fields
                raw.seek(info.header_offset)
                local = raw.read(30)
                name_len, extra_len = struct.unpack("<HH", local[26:30])
                where = (info.header_offset + 30 + name_len + extra_len + header_bytes, nbytes)
            out[name[len("series/") : -len(".npy")]] = (shape, dtype, where)
    return out


@functools.lru_cache(maxsize=64)
def _npy_header(head: bytes) -> Optional[tuple]:
    """(shape, fortran_order, dtype) of a version 1 or 2 ``.npy`` header, parsed by numpy (the
    chunks of a run share their headers, so each is parsed once); None for other versions."""
    f = io.BytesIO(head)
    version = np.lib.format.read_magic(f)
    if version == (1, 0):
        return np.lib.format.read_array_header_1_0(f)
    if version == (2, 0):
        return np.lib.format.read_array_header_2_0(f)
    return None


def _array_bytes(path: Path, name: str, member: tuple) -> bytes:
    """The C-order bytes of channel ``name`` of a chunk: copied from the file where the chunk
    stores them as they are (its SHA-256 was checked before the join), else read as an array."""
    where = member[2]
    if where is None:
        with np.load(path) as data:
            return np.ascontiguousarray(data[f"series/{name}"]).tobytes()
    offset, nbytes = where
    with open(path, "rb") as f:
        f.seek(offset)
        data = f.read(nbytes)
    if len(data) != nbytes:
        raise OSError(f"{path} is shorter than its zip directory says")
    return data


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _write_synced(path: Path, data) -> None:
    with open(path, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())


def _fsync_dir(path: Path) -> None:
    """Make the renames in ``path`` durable (where the platform allows it)."""
    try:
        fd = os.open(path, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


def _chunk_run_id(path: Path) -> Optional[str]:
    """The run id stored inside a chunk, or None if it cannot be read."""
    try:
        with open(path, "rb") as f, np.load(f) as data:
            return str(data["meta/run_id"]) if "meta/run_id" in data.files else None
    except Exception:  # noqa: BLE001 - an unreadable chunk has no run id
        return None


def _chunk_end(path: Path, run_id: Optional[str]) -> list:
    """``[(steps_done, time_step_s)]`` of a readable chunk of run ``run_id``, else ``[]``."""
    try:
        with open(path, "rb") as f, np.load(f) as data:
            if run_id is not None and str(data["meta/run_id"]) != run_id:
                return []
            return [(int(data["checkpoint/steps_done"]), float(data["checkpoint/time_step_s"]))]
    except Exception:  # noqa: BLE001 - an unreadable chunk tells nothing
        return []


def _jsonable(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot write {type(value).__name__} to JSON")


def load_series(path, names: Optional[Sequence[str]] = None) -> dict:
    """Read a run's series (``DIR`` or the file itself) into a dict of arrays: every channel,
    or those of ``names`` that the series holds."""
    path = Path(path)
    if not path.exists():
        raise CaseError(f"{str(path)!r} does not exist: expected a run folder or its series file")
    if path.is_dir():
        for name in ("series.npz", "series.nc"):
            if (path / name).exists():
                path = path / name
                break
        else:
            raise CaseError(
                f"{str(path)!r} holds no series.npz or series.nc (is the run "
                "finished? 'railcyc resume' joins the chunks of a stopped run)"
            )
    if path.suffix == ".nc":
        from scipy.io import netcdf_file

        with netcdf_file(path, "r", mmap=False) as nc:
            # the channels only: time is the coordinate "time"; the other coordinate and
            # auxiliary variables label axes, and none of them runs along time
            return {
                ("time_s" if k == "time" else k): np.array(v[:])
                for k, v in nc.variables.items()
                if "time" in v.dimensions
                and (names is None or ("time_s" if k == "time" else k) in names)
            }
    with np.load(path) as data:
        return {k: data[k] for k in data.files if names is None or k in names}

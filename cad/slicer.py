"""PrusaSlicer cross-check: slice a mesh to G-code and read the slicer's own material/time figures.

Absence of ``prusa-slicer`` and slicer failures are reported in the :class:`SliceResult`
(``available`` / ``ok`` / ``message``), never raised; only bad arguments raise SlicerError.
The slice uses the PrintSettings nozzle, layer height, perimeters, infill fraction and filament,
with ``solid_layers`` top and bottom skin layers (4 x 0.2 mm by default, the min wall of the shell model
of cad.printability.estimate_material); the slicer adds its own skirt and a thicker first layer.

The slicer's "filament used" is everything it extrudes: the part, its support and the skirt. The
G-code marks each extrusion with its feature (``;TYPE:Support material`` ...), so one slice also
gives the part alone and the support alone (:func:`feature_extrusion`); on a proximal phalanx the
part-only figure equals a second slice without support to within the skirt's few millimetres.
"""
from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import tempfile
from dataclasses import asdict, dataclass
from pathlib import Path

import trimesh

from linkfinger.cad.errors import InputError
from linkfinger.cad.print_settings import PrintSettings

EXECUTABLE = "prusa-slicer"


class SlicerError(InputError):
    """Bad argument to the slicer wrapper."""


@dataclass(frozen=True)
class SliceResult:
    available: bool  # prusa-slicer found on PATH
    ok: bool  # slicing succeeded and the G-code carried all three figures
    message: str
    filament_mass: float | None = None  # g
    filament_length: float | None = None  # mm
    filament_volume: float | None = None  # cm^3
    print_time: float | None = None  # s, "normal mode" estimate
    # filament_mass split by feature (g; None when the G-code carries no feature comments):
    part_mass: float | None = None  # perimeters, skins, infill, bridges: the part itself
    support_mass: float | None = None  # support material and its interface layers
    other_mass: float | None = None  # skirt/brim, custom G-code, wipe tower

    def to_dict(self) -> dict:
        return asdict(self)


def find_prusa_slicer() -> str | None:
    """Absolute path of prusa-slicer on PATH, or None."""
    return shutil.which(EXECUTABLE)


_FIGURES = {
    "filament_mass": r"^; filament used \[g\] = (.+)$",
    "filament_length": r"^; filament used \[mm\] = (.+)$",
    "filament_volume": r"^; filament used \[cm3\] = (.+)$",
    "print_time": r"^; estimated printing time \(normal mode\) = (.+)$",
}
_DURATION_UNITS = {"d": 86400.0, "h": 3600.0, "m": 60.0, "s": 1.0}


def parse_duration(text: str) -> float:
    """'1d 2h 3m 4s' (any subset, in that order) -> seconds."""
    parts = re.findall(r"(\d+(?:\.\d+)?)\s*([dhms])\b", text)
    if not parts or re.sub(r"\d+(?:\.\d+)?\s*[dhms]\b", "", text).strip():
        raise SlicerError(f"print time = {text!r} is not of the form '[Nd] [Nh] [Nm] Ns'")
    return sum(float(number) * _DURATION_UNITS[unit] for number, unit in parts)


def parse_gcode_figures(gcode: str) -> dict[str, float]:
    """Figures found in the G-code comments; a multi-extruder list ("1.2, 0.0") is summed."""
    figures = {}
    for key, pattern in _FIGURES.items():
        match = re.search(pattern, gcode, flags=re.MULTILINE)
        if match is None:
            continue
        text = match.group(1).strip()
        if key == "print_time":
            figures[key] = parse_duration(text)
        else:
            try:
                figures[key] = sum(float(v) for v in text.split(","))
            except ValueError:
                raise SlicerError(f"{key} = {text!r} in the G-code is not a number list") from None
    return figures


SUPPORT_FEATURES = ("Support material", "Support material interface")
OTHER_FEATURES = ("Skirt/Brim", "Custom", "Wipe tower", "")  # "": extrusion before any ;TYPE: comment
# the lines that matter: feature comments, moves, E resets and the E mode (one C-level scan)
_GCODE_LINE = re.compile(r"^(?:;TYPE:(?P<feature>[^\n]*)|(?P<command>G[01]|G92|M8[23])(?=[ \t;\n]|$)(?P<args>[^;\n]*))",
                         re.MULTILINE)
_E_WORD = re.compile(r"\bE(-?(?:\d+\.?\d*|\.\d+))")


def feature_extrusion(gcode: str) -> dict[str, float]:
    """Filament length (mm) fed by the extruding moves of each ``;TYPE:`` feature.

    An extruding move is a G0/G1 with X or Y whose E advances; E-only moves are the retractions and
    the re-primes after them, which cancel. Absolute (M82, the default) and relative (M83) E and
    G92 resets are followed. The sum equals the slicer's "filament used [mm]".
    """
    out: dict[str, float] = {}
    feature, e, relative = "", 0.0, False
    for line in _GCODE_LINE.finditer(gcode):
        command = line.group("command")
        if command is None:
            feature = line.group("feature").strip()
        elif command in ("M82", "M83"):
            relative = command == "M83"
        else:
            args = line.group("args")
            word = _E_WORD.search(args)
            if word is None:
                continue
            value = float(word.group(1))
            if command == "G92":
                e = value
                continue
            delta = value if relative else value - e
            e = e + delta if relative else value
            if delta > 0.0 and ("X" in args or "Y" in args):
                out[feature] = out.get(feature, 0.0) + delta
    return out


def mass_by_feature(gcode: str, filament_mass: float, filament_length: float) -> dict[str, float] | None:
    """The slicer's ``filament_mass`` split into part/support/other masses (g) in proportion to each
    feature's filament length; None when the features do not add up to ``filament_length`` (within 1 %)
    or the G-code names none."""
    lengths = feature_extrusion(gcode)
    total = sum(lengths.values())
    if not lengths or set(lengths) == {""} or not abs(total - filament_length) <= 0.01 * max(filament_length, 1e-9):
        return None
    support = sum(v for k, v in lengths.items() if k in SUPPORT_FEATURES)
    other = sum(v for k, v in lengths.items() if k in OTHER_FEATURES)
    per_mm = filament_mass / total
    return {"part_mass": (total - support - other) * per_mm, "support_mass": support * per_mm,
            "other_mass": other * per_mm}


def slicer_arguments(settings: PrintSettings) -> list[str]:
    skin_layers = settings.solid_layers
    return ["--nozzle-diameter", f"{settings.nozzle_diameter:g}",
            "--filament-diameter", f"{settings.filament_diameter:g}",
            "--filament-density", f"{settings.density:g}",
            "--layer-height", f"{settings.layer_height:g}",
            "--perimeters", str(settings.perimeters),
            "--top-solid-layers", str(skin_layers), "--bottom-solid-layers", str(skin_layers),
            "--fill-density", f"{100.0 * settings.infill_fraction:g}%"] + (
        # PrusaSlicer's default sparse pattern (gyroid) refuses 100 %: solid parts are filled with lines
        ["--fill-pattern", "rectilinear"] if settings.infill_fraction >= 1.0 else [])


def _run(command: list[str], timeout: float) -> tuple[int, str]:
    """Run in its own process group so a timeout also ends any children holding the pipes."""
    with subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          start_new_session=True) as process:
        try:
            stdout, stderr = process.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            os.killpg(process.pid, signal.SIGKILL)
            process.communicate()
            raise
    return process.returncode, stderr or stdout


def slice_stl(stl_path: str | Path, settings: PrintSettings | None = None, timeout: float = 120.0,
              extra_args: tuple[str, ...] = ()) -> SliceResult:
    """Slice an STL with prusa-slicer in a temporary directory and parse the G-code figures."""
    settings = settings or PrintSettings()
    settings.validate()
    if not (isinstance(timeout, (int, float)) and 0 < timeout <= 3600):
        raise SlicerError(f"timeout = {timeout!r} s must be in (0, 3600]")
    stl_path = Path(stl_path)
    if not stl_path.is_file():
        raise SlicerError(f"stl_path = {str(stl_path)!r} is not an existing file")
    executable = find_prusa_slicer()
    if executable is None:
        return SliceResult(False, False, f"{EXECUTABLE} not found on PATH")
    with tempfile.TemporaryDirectory(prefix="linkfinger-slice-") as tmp:
        gcode_path = Path(tmp) / (stl_path.stem + ".gcode")
        command = [executable, "--export-gcode", "-o", str(gcode_path), *slicer_arguments(settings),
                   *extra_args, str(stl_path)]
        try:
            returncode, output = _run(command, timeout)
        except subprocess.TimeoutExpired:
            return SliceResult(True, False, f"{EXECUTABLE} timed out after {timeout:g} s")
        except OSError as error:
            return SliceResult(True, False, f"{EXECUTABLE} could not start: {error}")
        if returncode != 0 or not gcode_path.is_file():
            tail = output.strip().splitlines()[-3:]
            return SliceResult(True, False, f"{EXECUTABLE} exit code {returncode}: {' | '.join(tail)}")
        gcode = gcode_path.read_text(errors="replace")
        try:
            figures = parse_gcode_figures(gcode)
        except SlicerError as error:
            return SliceResult(True, False, f"unreadable G-code: {error}")
        if "filament_mass" in figures and "filament_length" in figures:
            figures.update(mass_by_feature(gcode, figures["filament_mass"], figures["filament_length"]) or {})
    missing = sorted(set(_FIGURES) - set(figures))
    if missing:
        return SliceResult(True, False, f"G-code lacks {', '.join(missing)}", **figures)
    return SliceResult(True, True, "sliced", **figures)


def slice_mesh(mesh: trimesh.Trimesh, settings: PrintSettings | None = None, timeout: float = 120.0,
               extra_args: tuple[str, ...] = ()) -> SliceResult:
    """Write the mesh to a temporary binary STL and slice it (see :func:`slice_stl`)."""
    if not isinstance(mesh, trimesh.Trimesh) or len(mesh.faces) == 0:
        raise SlicerError(f"mesh = {type(mesh).__name__} must be a trimesh.Trimesh with faces")
    with tempfile.TemporaryDirectory(prefix="linkfinger-stl-") as tmp:
        stl_path = Path(tmp) / "part.stl"
        mesh.export(stl_path, file_type="stl")
        return slice_stl(stl_path, settings, timeout, extra_args)

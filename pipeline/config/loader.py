"""The one TOML file a designer edits, and ``--set`` overrides.

Each top-level TOML table is a *section*, bound to one parameter dataclass somewhere inside
:class:`Config` (``[linkage]`` is ``config.design.linkage``). A file may set any subset of keys;
everything else keeps the paper's defaults. Unknown sections and keys are rejected with the closest
valid name suggested, every value is range-checked by its declaration (:mod:`cad.params`), and the
whole design is then validated, so a bad value is reported before anything is computed.
"""

from __future__ import annotations

import dataclasses
import difflib
import hashlib
import json
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from linkfinger.cad.design import Design
from linkfinger.cad.params import ParameterError, check_fields, check_value, describe_range, parameter_fields
from linkfinger.cad.print_settings import PrintSettings, PrintSettingsError
from linkfinger.pipeline.config.settings import CheckOptions, FeaOptions, LoadCase, MaterialChoice
from linkfinger.pipeline.errors import InputError


class ConfigError(InputError):
    """The configuration file or an override cannot be used (one-line message)."""


@dataclass(frozen=True)
class Config:
    design: Design = Design()
    loads: LoadCase = LoadCase()
    material: MaterialChoice = MaterialChoice()
    fea: FeaOptions = FeaOptions()
    check: CheckOptions = CheckOptions()
    printer: PrintSettings = PrintSettings()

    @property
    def print_settings(self) -> PrintSettings:
        """``printer`` as the print checks and the slicer take it: the filament density, unless set,
        is the material's (material.density, or its table value). ``printer`` itself keeps None, so
        the parameters' differences and hash see only what the user set."""
        if self.printer.filament_density is not None:
            return self.printer
        return dataclasses.replace(self.printer, filament_density=self.material.resolve().density)

    def validate(self) -> Config:
        """Range-check every section, then each section's own cross-field rules."""
        self.design.validate()
        # the frame model loads the pad at K through a J-K member, which must have a length
        if not self.design.linkage.JK > 0.0:
            raise ParameterError(
                "linkage.JK", self.design.linkage.JK,
                "must be > 0 mm for the frame FEA (the tip load reaches the bone through the J-K member)", "mm",
            )
        for name, obj in sections(self).items():
            if _SECTION_PATHS[name][0] == "design":
                continue
            check_fields(obj, name)
            try:
                if hasattr(obj, "validate"):
                    obj.validate()
            except PrintSettingsError as exc:
                raise ConfigError(f"{name}.{exc}") from None
        printer = self.printer
        if self.material.as_printed and printer.infill_fraction == 0.0 and printer.solid_layers == 0:
            # nothing would join the perimeters of a layer to the next: no section to analyse
            raise ParameterError("print.solid_layers", 0, "must be >= 1 when print.infill_fraction = 0 and "
                                 "material.as_printed = true (the parts would be bare perimeter walls)")
        return self


# Section name -> attribute path inside Config. Sections whose attribute does not exist (yet) are
# skipped, so adding a field to Design or Config is all it takes to expose a new table.
_SECTION_PATHS: dict[str, tuple[str, ...]] = {
    "linkage": ("design", "linkage"),
    "parts": ("design", "parts"),
    "print": ("printer",),
    "loads": ("loads",),
    "material": ("material",),
    "fea": ("fea",),
    "check": ("check",),
}


def _get_path(obj, path):
    for attr in path:
        obj = getattr(obj, attr)
    return obj


def _replace_path(obj, path, value):
    if not path:
        return value
    child = getattr(obj, path[0])
    return dataclasses.replace(obj, **{path[0]: _replace_path(child, path[1:], value)})


def sections(config: Config | None = None) -> dict[str, Any]:
    """The sections this build knows: name -> the current parameter object."""
    config = config or Config()
    out = {}
    for name, path in _SECTION_PATHS.items():
        try:
            out[name] = _get_path(config, path)
        except AttributeError:
            continue
    return out


def _suggest(word: str, candidates) -> str:
    lowered = {c.lower(): c for c in candidates}
    close = difflib.get_close_matches(word.lower(), list(lowered), n=1, cutoff=0.5)
    return f" (did you mean '{lowered[close[0]]}'?)" if close else ""


# keys that an older linkfinger accepted: using one names its replacement instead of "unknown key"
RENAMED = {
    "fea.sweep_poses": ("fea.sweep_grid", "poses per axis of the (CD, DG) grid over the whole stroke box; "
                        "the sweep no longer follows the CD = DG path"),
    "parts.string_diameter": ("parts.string_channel_diameter", "the channels the strings run through; the "
                              "string itself is loads.string_diameter"),
}


def _section_fields(obj) -> dict[str, dataclasses.Field]:
    return {f.name: f for f in parameter_fields(obj)}


def apply_mapping(config: Config, data: dict, source: str = "config") -> Config:
    """Return ``config`` with the sections/keys of ``data`` applied (no cross-field validation)."""
    known = sections(config)
    for section_name, table in data.items():
        if section_name not in known:
            raise ConfigError(
                f"{source}: unknown section [{section_name}]{_suggest(section_name, known)}; "
                f"valid sections: {', '.join(known)}"
            )
        if not isinstance(table, dict):
            raise ConfigError(f"{source}: '{section_name}' must be a table [{section_name}], got {table!r}")
        obj = known[section_name]
        fields = _section_fields(obj)
        changes = {}
        for key, value in table.items():
            if f"{section_name}.{key}" in RENAMED:
                new, meaning = RENAMED[f"{section_name}.{key}"]
                raise ConfigError(f"{source}: {section_name}.{key} was replaced by {new} ({meaning})")
            if key not in fields:
                raise ConfigError(
                    f"{source}: unknown key {section_name}.{key}{_suggest(key, fields)}; "
                    f"valid keys in [{section_name}]: {', '.join(fields)}"
                )
            changes[key] = check_value(f"{section_name}.{key}", value, fields[key].metadata)
        try:
            obj = dataclasses.replace(obj, **changes)
        except ParameterError:
            raise
        except ValueError as exc:  # a section that checks itself on construction
            raise ConfigError(f"{source}: {section_name}.{exc}") from None
        config = _replace_path(config, _SECTION_PATHS[section_name], obj)
        known[section_name] = obj
    return config


def apply_override(config: Config, key: str, value, source: str = "option") -> Config:
    """``config`` with one ``section.key`` set (range-checked and validated like the file)."""
    section, name = key.split(".")
    return apply_mapping(config, {section: {name: value}}, source=source).validate()


def parse_override(text: str) -> dict:
    """``section.key=value`` -> {section: {key: value}}; the value is read as a TOML value."""
    if "=" not in text:
        raise ConfigError(f"--set {text!r}: expected section.key=value, e.g. --set linkage.AB=42")
    key, raw = (part.strip() for part in text.split("=", 1))
    if key.count(".") != 1 or not all(key.split(".")):
        raise ConfigError(f"--set {text!r}: the key must be section.key, e.g. linkage.AB")
    section, name = key.split(".")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        lowered = raw.lower()
        if lowered in ("nan", "+nan", "-nan", "inf", "+inf", "-inf"):
            value = float(lowered)
        else:
            value = raw
    return {section: {name: value}}


def read_toml(path: str | Path) -> dict:
    path = Path(path)
    if path.exists() and not path.is_dir() and not path.is_file():
        # reading a FIFO with no writer would block for ever
        raise ConfigError(f"config '{path}': not a regular file (a FIFO, socket or device), expected a TOML file")
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        raise ConfigError(f"config '{path}': no such file") from None
    except IsADirectoryError:
        raise ConfigError(f"config '{path}': is a directory, expected a TOML file") from None
    except PermissionError:
        raise ConfigError(f"config '{path}': permission denied") from None
    except UnicodeDecodeError as exc:
        raise ConfigError(f"config '{path}': not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise ConfigError(f"config '{path}': cannot read ({exc.strerror})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"config '{path}': TOML syntax error: {exc}") from None


def load_config(path: str | Path | None = None, overrides: list[str] | tuple[str, ...] = ()) -> Config:
    """The validated configuration: defaults, then the file at ``path``, then each override."""
    config = Config()
    if path is not None:
        config = apply_mapping(config, read_toml(path), source=str(path))
    for text in overrides:
        config = apply_mapping(config, parse_override(text), source="--set")
    return config.validate()


def to_mapping(config: Config) -> dict:
    """Every section and key with its current value (what a full TOML file would hold)."""
    return {
        name: {f.name: getattr(obj, f.name) for f in parameter_fields(obj)}
        for name, obj in sections(config).items()
    }


def differences(config: Config) -> dict:
    """Keys whose value differs from the default: {"section.key": {"value": v, "default": d}}."""
    ours, base = to_mapping(config), to_mapping(Config())
    return {
        f"{s}.{k}": {"value": v, "default": base[s][k]}
        for s, table in ours.items()
        for k, v in table.items()
        if v != base[s][k]
    }


def parameters_hash(config: Config) -> str:
    """A short, stable fingerprint of every parameter value (for provenance)."""
    text = json.dumps(to_mapping(config), sort_keys=True, default=list)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, tuple):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    return str(value)


def default_toml() -> str:
    """A commented configuration file holding every key at its default."""
    lines = [
        "# linkfinger design file (units: mm, N, MPa, degrees).",
        "# Every key is optional: delete a line to use its default, which is the value shown.",
        "",
    ]
    for name, obj in sections().items():
        doc = (type(obj).__doc__ or "").strip().splitlines()
        lines.append(f"[{name}]")
        if doc:
            lines.append(f"# {doc[0]}")
        for f in parameter_fields(obj):
            unit = f" [{f.metadata['unit']}]" if f.metadata.get("unit") else ""
            lines.append(f"# {f.metadata.get('doc', '')}{unit}; {describe_range(f.metadata)}")
            value = getattr(obj, f.name)
            if value is None:
                lines.append(f"# {f.name} = (automatic: {f.metadata['auto']})")
            else:
                lines.append(f"{f.name} = {_toml_value(value)}")
        lines.append("")
    return "\n".join(lines)

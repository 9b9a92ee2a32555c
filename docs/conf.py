"""Sphinx configuration of octospar's documentation site (``make docs``).

The pages are Markdown (MyST); the API reference comes from the numpydoc docstrings (autodoc +
numpydoc). Some pages are partly generated at build time from the code itself, so they cannot
drift from it: a page's line ``<!-- octospar:NAME -->`` is replaced by the Markdown that
:data:`GENERATORS` makes for NAME (the configuration reference from ``octospar.params.json_schema()``,
the spec formats from their pydantic models, the tuning spaces, the CLI's help). Nothing generated
is written into the source tree.

The site is built and read offline: the theme (furo) bundles its assets, no page loads anything
from another host (``tests/test_docs_site.py`` checks it in headless Chromium).
"""

from __future__ import annotations

import importlib
import json
import re
from pathlib import Path
from typing import Any

import octospar

project = "octospar"
author = "octospar developers"
copyright = "octospar developers, MIT licence"
release = version = octospar.__version__

extensions = ["myst_parser", "sphinx.ext.autodoc", "numpydoc"]
source_suffix = {".md": "markdown"}
root_doc = "index"
exclude_patterns = ["_build", "build", "Thumbs.db", ".DS_Store"]

myst_enable_extensions = ["colon_fence", "deflist"]
myst_heading_anchors = 3  # `[text](page.md#a-heading)` links to headings down to ###

autodoc_member_order = "bysource"
autodoc_typehints = "none"  # the numpydoc sections and signatures say it; the hints are long unions
autodoc_default_options = {"members": True, "show-inheritance": False}
numpydoc_show_class_members = False  # autodoc lists them; numpydoc's summary tables would repeat them
numpydoc_class_members_toctree = False
numpydoc_validation_checks: set[str] = set()
autosummary_generate = False  # numpydoc loads autosummary; nothing here needs its stub pages

html_theme = "furo"
html_title = f"octospar {release}"
html_copy_source = False
html_show_sourcelink = False
html_last_updated_fmt = None
html_theme_options = {"navigation_with_keys": True}
# nothing from another host: no web fonts, no analytics, no MathJax from a CDN (no page has math)
html_use_opensearch = ""

suppress_warnings = ["myst.header"]  # the measurement logs in docs/ start some pages at ## under a #

DOCS = Path(__file__).resolve().parent


# --- generated parts -------------------------------------------------------------------------------------

_ROLE = re.compile(r":[a-z]+:`~?([^`]+)`")
_ERRATUM = re.compile(r"\bE(\d{1,2})\b")
#: the errata docs/errata.md defines (each under a target ``(eN)=``)
ERRATA = {int(n) for n in re.findall(r"^\(e(\d+)\)=$", (DOCS / "errata.md").read_text(encoding="utf-8"), re.M)}


def _md(text: str | None) -> str:
    """A docstring or schema description as one line of table-safe Markdown, its errata linked."""
    if not text:
        return ""
    text = _ROLE.sub(r"`\1`", text).replace("``", "`")
    text = " ".join(text.split()).replace("|", "\\|")
    parts = text.split("`")  # odd parts are code
    return "`".join(p if k % 2 else _ERRATUM.sub(_errata_link, p) for k, p in enumerate(parts))


def _errata_link(m: re.Match[str]) -> str:
    return f"[{m.group(0)}](#e{m.group(1)})" if int(m.group(1)) in ERRATA else m.group(0)


def _compact(value: Any, limit: int = 60) -> str:
    """A default value as inline code, cut where it is long."""
    text = json.dumps(value, separators=(", ", ": "), ensure_ascii=False)
    if len(text) > limit:
        text = text[: limit - 1] + "…"
    return "`" + text.replace("|", "\\|").replace("`", "'") + "`"


def _number(v: Any) -> str:
    return f"{v:g}" if isinstance(v, float) else str(v)


def _bounds(node: dict[str, Any]) -> str:
    """≥/>/≤/< bounds of a schema node (an array's: of its entries, when they share them)."""
    for option in node.get("anyOf", []):
        if option.get("type") != "null":
            return _bounds(option)
    parts = []
    for key, sign in (("minimum", "≥"), ("exclusiveMinimum", ">"), ("maximum", "≤"), ("exclusiveMaximum", "<")):
        if key in node:
            parts.append(f"{sign} {_number(node[key])}")
    for key, what in (("minLength", "length ≥"), ("maxLength", "length ≤"), ("minItems", "items ≥")):
        if key in node and not (key == "minItems" and node.get("maxItems") == node[key]):
            parts.append(f"{what} {node[key]}")
    if "pattern" in node:
        parts.append(f"matches `{node['pattern']}`")
    entries = node.get("prefixItems") or ([node["items"]] if isinstance(node.get("items"), dict) else [])
    inner = {_bounds(e) for e in entries}
    if len(inner) == 1 and (only := inner.pop()):
        parts.append(f"each {only}")
    return ", ".join(parts)


def _type(node: dict[str, Any]) -> str:
    """A schema node's type in words."""
    if "$ref" in node:
        return node["$ref"].rsplit("/", 1)[-1]
    if "anyOf" in node:
        kinds = [_type(option) for option in node["anyOf"]]
        return " or ".join(dict.fromkeys(kinds))
    if "enum" in node:
        return "one of " + ", ".join(f"`{v}`" for v in node["enum"])
    if "const" in node:
        return f"`{node['const']}`"
    kind = node.get("type", "any")
    if kind == "array":
        if "prefixItems" in node:
            inner = list(dict.fromkeys(_type(e) for e in node["prefixItems"]))
            return f"{len(node['prefixItems'])} × {inner[0]}" if len(inner) == 1 else f"[{', '.join(inner)}]"
        return f"list of {_type(node['items'])}" if isinstance(node.get("items"), dict) else "list"
    if kind == "object":
        return "mapping"
    return str(kind)


def _refs(node: Any) -> list[str]:
    """The ``$defs`` names a node refers to."""
    if isinstance(node, dict):
        own = [node["$ref"].rsplit("/", 1)[-1]] if "$ref" in node else []
        return own + [r for v in node.values() for r in _refs(v)]
    if isinstance(node, list):
        return [r for v in node for r in _refs(v)]
    return []


def _field_table(model: dict[str, Any], presets: dict[str, Any] | None = None) -> list[str]:
    """The Markdown table of a schema object's fields."""
    props = model.get("properties", {})
    required = set(model.get("required", []))
    head = "| field | type | bounds | default | description |"
    rows = [head, "|---|---|---|---|---|"]
    for name, node in props.items():
        default = "required" if name in required or "default" not in node else _compact(node["default"])
        if "$ref" in node:
            default = "see below"
        description = _md(node.get("description") or node.get("title"))
        if presets:
            differ = [f"`{p}`: {_compact(v, 40)}" for p, v in presets.get(name, {}).items()]
            if differ:
                description += ("<br>" if description else "") + "presets: " + "; ".join(differ)
        rows.append(f"| `{name}` | {_md(_type(node))} | {_bounds(node)} | {default} | {description} |")
    return rows


def _preset_differences(section: str) -> dict[str, dict[str, Any]]:
    """{field: {preset: value}} where a preset's value differs from the field's default."""
    from octospar.params import Config, to_dict
    from octospar.params.config import PRESETS, preset

    base = to_dict(Config()).get(section, {})
    out: dict[str, dict[str, Any]] = {}
    for name in PRESETS:
        own = to_dict(preset(name)).get(section, {})
        if not isinstance(own, dict):
            continue
        for field, value in own.items():
            if value != base.get(field):
                out.setdefault(field, {})[name] = value
    return out


def _schema_sections(schema: dict[str, Any], top: str, prefix: str, level: str = "##") -> list[str]:
    """One heading and table per object: the top level, then each object it refers to."""
    defs = schema.get("$defs", {})
    lines = [f"{level} `{top}`", "", _md(schema.get("description")), "", *_field_table(schema), ""]
    seen: set[str] = set()
    for field, node in schema.get("properties", {}).items():
        for ref in _refs(node):
            if ref in seen:
                continue
            seen.add(ref)
            sub = defs[ref]
            lines += [f"{level}# `{prefix}{field}` ({ref})", "", _md(sub.get("description")), ""]
            lines += [*_field_table(sub), ""]
            for name, inner in sub.get("properties", {}).items():
                for deeper in _refs(inner):
                    if deeper not in seen:
                        seen.add(deeper)
                        lines += [f"{level}## `{prefix}{field}.{name}` ({deeper})", "",
                                  _md(defs[deeper].get("description")), "", *_field_table(defs[deeper]), ""]  # fmt: skip
    return lines


def config_reference() -> str:
    """Every config section and field, from ``octospar.params.json_schema()``, with the presets' values."""
    from octospar.params import json_schema
    from octospar.params.config import PRESETS

    schema = json_schema()
    defs = schema["$defs"]
    sections = {k: v for k, v in schema["properties"].items() if "$ref" in v}
    top = {k: v for k, v in schema["properties"].items() if "$ref" not in v}
    lines = []
    if top:  # keys of the file itself, beside the sections (``preset:``)
        lines += ["## Top-level keys", "", *_field_table({"properties": top}), ""]
    lines += ["## Sections", "", "| section | what it sets |", "|---|---|"]
    for section, node in sections.items():
        ref = node["$ref"].rsplit("/", 1)[-1]
        summary = _md(defs[ref].get("description", "").split("\n\n")[0])
        lines.append(f"| [`{section}`](#config-{section.replace('_', '-')}) | {summary} |")
    lines += ["", "Presets: " + ", ".join(f"`{p}`" for p in PRESETS) + ".", ""]
    for section, node in sections.items():
        ref = node["$ref"].rsplit("/", 1)[-1]
        model = defs[ref]
        lines += [f"(config-{section.replace('_', '-')})=", f"## `{section}`", "", _md(model.get("description")), ""]
        lines += [*_field_table(model, _preset_differences(section)), ""]
        for field, inner in model.get("properties", {}).items():
            for sub in dict.fromkeys(_refs(inner)):
                lines += [f"### `{section}.{field}` ({sub})", "", _md(defs[sub].get("description")), ""]
                lines += [*_field_table(defs[sub]), ""]
    return "\n".join(lines)


def campaign_spec_reference() -> str:
    """The campaign spec's fields, from its pydantic model."""
    from octospar.studies.campaign.runs import SPECIAL
    from octospar.studies.campaign.spec import CampaignSpec, Draw

    lines = _schema_sections(CampaignSpec.model_json_schema(), "campaign spec", "")
    lines += ["### A random axis (Draw)", "", _md(Draw.__doc__), "", *_field_table(Draw.model_json_schema()), ""]
    lines += ["Axes that are not config paths: " + ", ".join(f"`{s}`" for s in SPECIAL) + ".", ""]
    return "\n".join(lines)


def tuning_spec_reference() -> str:
    """The tuning spec's fields, its objectives' default flights and the parameter spaces."""
    from octospar.studies.tuning.space import SPACES
    from octospar.studies.tuning.spec import DEFAULT_KIND, KIND_DEFAULTS, TuningSpec

    lines = _schema_sections(TuningSpec.model_json_schema(), "tuning spec", "")
    lines += ["### Each objective's own flight", "",
              "A spec's `objective:` starts from these values for its `kind` (then the spec's own keys win):", "",
              "| kind | default for | flight defaults |", "|---|---|---|"]  # fmt: skip
    for kind, defaults in KIND_DEFAULTS.items():
        users = ", ".join(f"`{c}`" for c, k in DEFAULT_KIND.items() if k == kind) or "–"
        lines.append(f"| `{kind}` | {users} | {_compact(defaults, 120)} |")
    lines += ["", "## The parameter spaces", ""]
    for controller, space in SPACES.items():
        lines += [f"### `{controller}`", "", "| name | config path | span | scale | what |", "|---|---|---|---|---|"]
        for p in space:
            kind = "log" if p.log else "linear"
            if p.integer:
                kind = f"integers, step {p.step}" + (", log" if p.log else "")
            span = f"[{_number(p.low)}, {_number(p.high)}] ({kind})"
            scale = "" if p.scale == 1.0 else f"× {_number(p.scale)}"
            lines.append(f"| `{p.name}` | `{p.path}` | {span} | {scale} | {_md(p.description)} |")
        lines.append("")
    return "\n".join(lines)


def geometry_file_reference() -> str:
    """The geometry file's fields, its sections' and its motion's, from their pydantic models."""
    from pydantic import TypeAdapter

    from octospar.environment.geometry_file import COLUMNS, GeometryFile

    lines = _schema_sections(TypeAdapter(GeometryFile).json_schema(), "geometry file", "")
    lines += ["A sections CSV has a header line naming some of these columns: "
              + ", ".join(f"`{c}`" for c in COLUMNS) + ".", ""]  # fmt: skip
    return "\n".join(lines)


def mission_spec_reference() -> str:
    """The mission spec's fields, from its pydantic model."""
    from octospar.inspection.spec import MissionSpec

    return "\n".join(_schema_sections(MissionSpec.model_json_schema(), "mission spec", ""))


def seeds_reference() -> str:
    """The reserved evaluation seeds, from :mod:`octospar.params.seeds`."""
    from octospar.params.seeds import EVALUATION_SEED_MIN

    return f"Seeds from **{EVALUATION_SEED_MIN:,}** up are reserved for evaluation."


def cli_reference() -> str:
    """Every command's ``--help``, as the installed ``octospar`` prints it."""
    import click
    import typer

    from octospar.cli.main import app

    root = typer.main.get_command(app)

    def helped(cmd: Any, name: str) -> list[str]:
        ctx = click.Context(cmd, info_name=name, terminal_width=100, max_content_width=100)
        out = [f"## `{name}`" if name != "octospar" else "## `octospar`", "", "```text", cmd.get_help(ctx), "```", ""]
        for sub, inner in getattr(cmd, "commands", {}).items():
            out += helped(inner, f"{name} {sub}")
        return out

    return "\n".join(helped(root, "octospar"))


def api_reference() -> str:
    """The top-level API's automodule, or a note where ``octospar.api`` is not in this build."""
    try:
        importlib.import_module("octospar.api")
    except ImportError as exc:
        return (":::{note}\nThe top-level API module `octospar.api` could not be imported in this build "
                f"({_md(str(exc))}); its reference appears here once it is installed.\n:::\n")  # fmt: skip
    return "```{eval-rst}\n.. automodule:: octospar.api\n   :members:\n```\n"


#: the top-level pages that are not results; every other docs/*.md is one (measurements, dated)
NOT_RESULTS = ("index", "getting-started", "architecture", "errata")
#: the results' order; pages not named here follow, by name
RESULTS_ORDER = ("evaluation", "spar", "faults", "tuning")


def results_toctree() -> str:
    """The Results section's toctree: every top-level page that is not a guide, a reference or background."""
    found = sorted(p.stem for p in DOCS.glob("*.md") if p.stem not in NOT_RESULTS)
    ordered = [n for n in RESULTS_ORDER if n in found] + [n for n in found if n not in RESULTS_ORDER]
    return "```{toctree}\n:maxdepth: 1\n:caption: Results\n\n" + "\n".join(ordered) + "\n```\n"


#: the generated parts, by the name their placeholder gives
GENERATORS = {
    "config-schema": config_reference,
    "campaign-spec": campaign_spec_reference,
    "tuning-spec": tuning_spec_reference,
    "seeds": seeds_reference,
    "geometry-file": geometry_file_reference,
    "mission-spec": mission_spec_reference,
    "cli": cli_reference,
    "api": api_reference,
    "results": results_toctree,
}
_PLACEHOLDER = re.compile(r"<!-- octospar:([a-z-]+) -->")


def _fill(app: Any, docname: str, source: list[str]) -> None:
    def generated(match: re.Match[str]) -> str:
        name = match.group(1)
        if name not in GENERATORS:
            raise ValueError(f"{docname}: unknown generated part {name!r}; known: {', '.join(GENERATORS)}")
        return GENERATORS[name]()

    source[0] = _PLACEHOLDER.sub(generated, source[0])


_LITERAL = re.compile(r"(``.*?``|`[^`]*`)")
_BARS = re.compile(r"(?<![\\|])\|(?=\S)([^|\n]*?\S)\|(?!\|)")


def _docstring(app: Any, what: str, name: str, obj: Any, options: Any, lines: list[str]) -> None:
    """Escape |x| (an absolute value or a norm) so that reST does not read a substitution, and link
    every erratum a docstring cites (E15) to its definition in the errata page."""
    for i, line in enumerate(lines):
        if line.lstrip().startswith(("| ", "+-", "+=", ">>>")):  # a line block, a grid table, a doctest
            continue
        parts = _LITERAL.split(line)
        lines[i] = "".join(p if k % 2 else _ERRATUM.sub(_errata_ref, _BARS.sub(r"\\|\1\\|", p))
                           for k, p in enumerate(parts))  # fmt: skip


def _errata_ref(m: re.Match[str]) -> str:
    return f":ref:`{m.group(0)} <e{m.group(1)}>`" if int(m.group(1)) in ERRATA else m.group(0)


def _reread_generated(app: Any, env: Any, added: set[str], changed: set[str], removed: set[str]) -> list[str]:
    """Pages with generated parts are read again on every build: what they show may change without them."""
    return [name for name in env.found_docs if "<!-- octospar:" in (DOCS / f"{name}.md").read_text(encoding="utf-8")]


def setup(app: Any) -> dict[str, Any]:
    app.connect("source-read", _fill)
    app.connect("env-get-outdated", _reread_generated)
    app.connect("autodoc-process-docstring", _docstring, priority=400)
    return {"parallel_read_safe": True}

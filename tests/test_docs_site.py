"""The documentation site: it builds offline without a warning, every page opens in headless Chromium
without a console error or a request off the machine, every internal link resolves, the API pages name
the public functions, the configuration reference names every field, every erratum cited anywhere is
defined in ``docs/errata.md``, and the tutorials in ``examples/`` run (with short flights)."""

from __future__ import annotations

import functools
import html.parser
import http.server
import importlib
import json
import re
import subprocess
import sys
import threading
import time
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

from octospar.params import json_schema

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
EXAMPLES = ROOT / "examples"


def _missing_docs_toolchain() -> str | None:
    for module in ("sphinx", "myst_parser", "numpydoc", "furo"):
        try:
            importlib.import_module(module)
        except ImportError:
            return f"{module} is not installed (pip install -e '.[docs]'; make test installs it)"
    return None


needs_sphinx = pytest.mark.skipif(_missing_docs_toolchain() is not None, reason=str(_missing_docs_toolchain()))


@pytest.fixture(scope="session")
def site(tmp_path_factory) -> Path:
    """The site, built once per session as ``make docs`` builds it (warnings are errors)."""
    out = tmp_path_factory.mktemp("docs") / "html"
    proc = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-W", "--keep-going", "-q", str(DOCS), str(out)],
                          capture_output=True, text=True, timeout=600)  # fmt: skip
    assert proc.returncode == 0, f"sphinx failed:\n{proc.stderr[-4000:]}"
    return out


def pages(site: Path) -> list[Path]:
    return sorted(p for p in site.rglob("*.html") if "_static" not in p.parts)


class _Links(html.parser.HTMLParser):
    """The ids of a page and what it points at: (tag, target) of its links, images, scripts and stylesheets."""

    def __init__(self) -> None:
        super().__init__()
        self.ids: set[str] = set()
        self.refs: list[tuple[str, str]] = []

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        a = dict(attrs)
        if a.get("id"):
            self.ids.add(str(a["id"]))
        if tag == "a" and a.get("name"):
            self.ids.add(str(a["name"]))
        for key in ("href", "src"):
            if a.get(key) and tag in ("a", "img", "script", "link", "source", "iframe"):
                self.refs.append((tag, str(a[key])))


@functools.cache
def parsed(path: Path) -> _Links:
    p = _Links()
    p.feed(path.read_text(encoding="utf-8"))
    return p


# --- the build and the links ---------------------------------------------------------------------------


@needs_sphinx
def test_the_site_has_every_section(site):
    names = {str(p.relative_to(site)) for p in pages(site)}
    guides = {"design", "fly", "faults", "tune", "campaign", "inspect", "replay", "export-c", "own-blocks", "own-blade"}
    expected = {"index.html", "getting-started.html", "errata.html", "architecture.html", "faults.html", "spar.html",
                "tuning.html", "reference/api.html", "reference/configuration.html", "reference/campaign-spec.html",
                "reference/tuning-spec.html", "reference/geometry-file.html", "reference/mission-spec.html",
                "reference/cli.html"} | {f"guides/{g}.html" for g in guides}  # fmt: skip
    assert expected <= names, sorted(expected - names)


@needs_sphinx
def test_every_internal_link_resolves(site):
    broken = []
    for page in pages(site):
        for _, ref in parsed(page).refs:
            parts = urlsplit(ref)
            if parts.scheme or parts.netloc or ref.startswith(("mailto:", "data:", "javascript:")):
                continue  # external links are allowed as text; the browser test checks nothing loads from them
            target = page if not parts.path else (page.parent / unquote(parts.path)).resolve()
            if target.is_dir():
                target = target / "index.html"
            if not target.is_file():
                broken.append(f"{page.relative_to(site)}: {ref} (no file)")
            elif parts.fragment and target.suffix == ".html" and unquote(parts.fragment) not in parsed(target).ids:
                broken.append(f"{page.relative_to(site)}: {ref} (no such anchor)")
    assert not broken, "\n".join(broken[:40])


@needs_sphinx
def test_no_page_loads_anything_from_another_host(site):
    loads = [f"{page.relative_to(site)}: <{tag}> {ref}" for page in pages(site) for tag, ref in parsed(page).refs
             if tag != "a" and (urlsplit(ref).netloc or ref.startswith("//"))]  # fmt: skip
    assert not loads, "\n".join(loads)


# --- the API and configuration references --------------------------------------------------------------


def documented_modules() -> list[tuple[str, str, set[str]]]:
    """(page, module, excluded members) of every automodule in docs/reference/*.md."""
    out = []
    for md in sorted((DOCS / "reference").glob("*.md")):
        text = md.read_text(encoding="utf-8")
        for m in re.finditer(r"\.\. automodule:: (\S+)\n((?:   :[^\n]+\n)*)", text):
            excluded = re.search(r":exclude-members: ([^\n]+)", m.group(2))
            names = {n.strip() for n in excluded.group(1).split(",")} if excluded else set()
            out.append((md.stem, m.group(1), names))
    return out


@needs_sphinx
def test_the_api_pages_name_the_public_functions(site):
    missing = []
    for page, module, excluded in documented_modules():
        ids = parsed(site / "reference" / f"{page}.html").ids
        assert module in ids or f"module-{module}" in ids, f"{page}: {module} is not documented"
        mod = importlib.import_module(module)
        public = getattr(mod, "__all__", None) or [n for n, v in vars(mod).items()
                                                   if not n.startswith("_") and getattr(v, "__module__", None) == module]  # fmt: skip
        for name in public:
            if name in excluded or not callable(getattr(mod, name)):
                continue
            if f"{module}.{name}" not in ids:
                missing.append(f"reference/{page}: {module}.{name}")
    assert not missing, "\n".join(missing)
    # the names a user looks for first
    for page, target in [("params", "octospar.params.preset"), ("params", "octospar.params.load_config"),
                         ("studies", "octospar.studies.flights.fly"), ("studies", "octospar.studies.campaign.summarize"),
                         ("report", "octospar.report.replay.write_replay"), ("design", "octospar.design.search")]:  # fmt: skip
        assert target in parsed(site / "reference" / f"{page}.html").ids, target


@needs_sphinx
def test_the_top_level_api_page(site):
    ids = parsed(site / "reference" / "api.html").ids
    try:
        api = importlib.import_module("octospar.api")
    except ImportError:
        assert "octospar.api" in (site / "reference" / "api.html").read_text(encoding="utf-8")
        pytest.skip("octospar.api is not importable: its page says so instead")
    for name in {"preset", "load_config", "fly", "replay", "campaign", "tune"} | set(api.__all__):
        if callable(getattr(api, name)):
            assert f"octospar.api.{name}" in ids, name


def resolve(dotted: str) -> object:
    """The object a dotted name names: the longest importable module prefix, then attributes."""
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj: object = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for attr in parts[cut:]:
            obj = getattr(obj, attr)
        return obj
    raise ImportError(dotted)


def test_the_names_the_pages_use_exist():
    """Every ``octospar.x.y`` a guide, the getting-started page or a reference page names is importable."""
    texts = [DOCS / "index.md", DOCS / "getting-started.md", *(DOCS / "guides").glob("*.md"),
             *(DOCS / "reference").glob("*.md")]  # fmt: skip
    bad = []
    for md in texts:
        for name in sorted(set(re.findall(r"\boctospar(?:\.[A-Za-z_][A-Za-z0-9_]*)+", md.read_text(encoding="utf-8")))):
            try:
                resolve(name)
            except (ImportError, AttributeError) as exc:
                bad.append(f"{md.relative_to(ROOT)}: {name} ({exc})")
    assert not bad, "\n".join(bad)


@needs_sphinx
def test_the_configuration_reference_has_every_section_and_field(site):
    text = (site / "reference" / "configuration.html").read_text(encoding="utf-8")
    schema = json_schema()
    for section, node in schema["properties"].items():
        if "$ref" not in node:  # a key of the file itself (preset:)
            assert f'<span class="pre">{section}</span>' in text, section
            continue
        assert f'id="config-{section.replace("_", "-")}"' in text, section
        model = schema["$defs"][node["$ref"].rsplit("/", 1)[-1]]
        for field in model["properties"]:
            assert f"<code class=\"docutils literal notranslate\"><span class=\"pre\">{field}</span></code>" in text, (
                f"{section}.{field}")  # fmt: skip


@needs_sphinx
def test_the_spec_references_have_every_field(site):
    from octospar.studies.campaign.spec import CampaignSpec, FlightSpec
    from octospar.studies.tuning.space import SPACES
    from octospar.studies.tuning.spec import ObjectiveSpec, TuningSpec

    campaign = (site / "reference" / "campaign-spec.html").read_text(encoding="utf-8")
    tuning = (site / "reference" / "tuning-spec.html").read_text(encoding="utf-8")
    for text, models in ((campaign, (CampaignSpec, FlightSpec)), (tuning, (TuningSpec, ObjectiveSpec))):
        for model in models:
            for name, field in model.model_fields.items():
                assert f'<span class="pre">{field.alias or name}</span>' in text, f"{model.__name__}.{name}"
    assert "outcome" in campaign and "10,000" in campaign and "10,000" in tuning
    from octospar.environment.geometry_file import COLUMNS, GeometryFile
    from octospar.params.environment import Motion, Section

    geometry = (site / "reference" / "geometry-file.html").read_text(encoding="utf-8")
    from octospar.inspection.spec import Camera, Limits, MissionSpec, Station
    from octospar.params.environment import Obstacle

    mission = (site / "reference" / "mission-spec.html").read_text(encoding="utf-8")
    for model in (MissionSpec, Station, Limits, Camera):
        for name, field in model.model_fields.items():
            assert f'<span class="pre">{field.alias or name}</span>' in mission, f"{model.__name__}.{name}"
    for model in (GeometryFile, Section, Motion, Obstacle):
        for name in model.__dataclass_fields__:
            assert f'<span class="pre">{name}</span>' in geometry, f"{model.__name__}.{name}"
    assert all(f'<span class="pre">{c}</span>' in geometry for c in COLUMNS)
    for space in SPACES.values():
        for p in space:
            assert f'<span class="pre">{p.path}</span>' in tuning, p.path


# --- in the browser ------------------------------------------------------------------------------------


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, format, *args):  # noqa: A002  (the base class's name)
        pass


@pytest.fixture(scope="module")
def served(site):
    """The site over HTTP on 127.0.0.1 (an ephemeral port), as a reader would open it."""
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(site)))
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()
    server.server_close()


@needs_sphinx
def test_every_page_opens_without_an_error_or_a_request_off_the_machine(site, served, browser):
    local = urlsplit(served).netloc
    problems: list[str] = []
    context = browser.new_context()

    def guard(route):
        parts = urlsplit(route.request.url)
        if parts.scheme in ("http", "https", "ws", "wss") and parts.netloc != local:
            problems.append(f"request to another host: {route.request.url}")
            route.abort()
        else:
            route.continue_()

    context.route("**/*", guard)
    page = context.new_page()
    where = {"url": ""}
    page.on("console", lambda m: m.type == "error" and problems.append(f"{where['url']}: console error: {m.text}"))
    page.on("pageerror", lambda e: problems.append(f"{where['url']}: page error: {e}"))
    page.on("requestfailed", lambda r: problems.append(f"{where['url']}: failed request: {r.url} ({r.failure})"))
    page.on("response", lambda r: r.status >= 400 and problems.append(f"{where['url']}: HTTP {r.status}: {r.url}"))
    t0 = time.perf_counter()
    opened = 0
    for path in pages(site):
        where["url"] = url = f"{served}/{path.relative_to(site).as_posix()}"
        page.goto(url, wait_until="load")
        opened += 1
    page.goto(f"{served}/search.html?q=campaign", wait_until="load")  # the search runs in the page, offline
    page.wait_for_selector("#search-results li", timeout=20_000)
    context.close()
    assert opened >= 30
    assert not problems, "\n".join(problems[:40])
    assert time.perf_counter() - t0 < 120


# --- the errata are complete inside the project --------------------------------------------------------


def test_every_erratum_cited_is_defined_in_the_errata_page():
    errata = (DOCS / "errata.md").read_text(encoding="utf-8")
    defined = {int(n) for n in re.findall(r"^\(e(\d+)\)=\n### E\1 — ", errata, re.M)}
    cited: dict[int, str] = {}
    files = [*(ROOT / "src").rglob("*.py"), *DOCS.glob("**/*.md"), *(ROOT / "configs").rglob("*.yaml"),
             *EXAMPLES.glob("*"), ROOT / "README.md"]  # fmt: skip
    for path in files:
        if path.is_file():
            for n in re.findall(r"\bE(\d{1,2})\b", path.read_text(encoding="utf-8", errors="replace")):
                cited.setdefault(int(n), str(path.relative_to(ROOT)))
    undefined = {f"E{n} (cited in {where})" for n, where in cited.items() if n not in defined}
    assert not undefined, sorted(undefined)
    assert defined == set(range(1, max(defined) + 1)), "the errata are numbered without gaps"
    assert "SPEC" not in errata


# --- the tutorials run -----------------------------------------------------------------------------------

#: every script in examples/ with the arguments that keep it short, and a check of what it made
EXAMPLE_RUNS = {
    "first_flight.py": (
        ["--duration", "2"],
        lambda out, text: (out / "replay.html").is_file() and (out / "flight.json").is_file() and "completed" in text,
    ),
    "design_vehicle.py": (["--levels", "5"], lambda out, text: json.loads(out.read_text())["cam"] is not None),
    "small_campaign.py": (
        ["--duration", "2.2"],
        lambda out, text: "4 flown" in text and (out / "results.sqlite").is_file(),
    ),
    "small_tuning.py": (["--trials", "2", "--duration", "1"], lambda out, text: (out / "best.yaml").is_file()),
    "own_controller.py": (["--duration", "2"], lambda out, text: "PDHover: completed" in text),
    "own_blade.py": (
        ["--duration", "2"],
        lambda out, text: (
            "into my-blade" in text
            and (out / "replay.html").is_file()
            and "my-blade" in (out / "config.yaml").read_text()
        ),
    ),
}
OUT_ARG = {"first_flight.py": "flight", "design_vehicle.py": "vehicle.json", "small_campaign.py": "campaign",
           "small_tuning.py": "tuning", "own_blade.py": "flight"}  # fmt: skip


def test_every_example_is_run_by_a_test():
    tests = "".join(p.read_text(encoding="utf-8") for p in (ROOT / "tests").glob("test_*.py"))
    unrun = [p.name for p in sorted(EXAMPLES.glob("*.py")) if p.name not in tests]
    assert not unrun, f"examples no test runs: {unrun}"


@pytest.mark.parametrize("script", sorted(EXAMPLE_RUNS))
def test_example_runs(script, tmp_path):
    args, check = EXAMPLE_RUNS[script]
    out = tmp_path / OUT_ARG[script] if script in OUT_ARG else tmp_path
    argv = [*args, *(["--out", str(out)] if script in OUT_ARG else [])]
    proc = subprocess.run([sys.executable, str(EXAMPLES / script), *argv], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300)  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert check(out, proc.stdout), proc.stdout


def test_the_guides_show_the_examples():
    shown = "".join(
        p.read_text(encoding="utf-8") for p in [DOCS / "getting-started.md", *(DOCS / "guides").glob("*.md")]
    )
    for script in EXAMPLE_RUNS:
        assert f"examples/{script}" in shown, f"no guide shows examples/{script}"

"""The project's documentation stands on its own and agrees with the code.

Every file a README, doc, docstring, comment, Rust module doc, test or benchmark names must be in
the repository, with the section or item it cites; nothing may cite the developers' reference
files; docs/case-format.md lists every case key, default, output file and channel the code has;
and the tables of docs/paper-case.md and docs/contact.md are the numbers the code uses.
"""

from __future__ import annotations

import math
import re
import sys
from pathlib import Path

import pytest

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"

# Every text a user or a developer reads: the README and top-level notes, the docs, the package
# (docstrings and comments), the Rust kernel (module docs and comments), tests and benchmarks,
# and the build and CI files.
WALKED = sorted(
    p
    for p in {
        *ROOT.glob("*.md"),
        *DOCS.rglob("*.md"),
        *DOCS.rglob("*.py"),
        *(ROOT / "python").rglob("*.py"),
        *(ROOT / "python").rglob("*.pyi"),
        *(ROOT / "rust").rglob("*.rs"),
        *(ROOT / "tests").rglob("*.py"),
        *(ROOT / "benchmarks").rglob("*.py"),
        *(ROOT / "benchmarks").rglob("*.md"),
        *(ROOT / ".ci").glob("*"),
        ROOT / "pyproject.toml",
        ROOT / "Cargo.toml",
    }
    if p.is_file()
)
THIS_FILE = Path(__file__).resolve()

# A path that starts at a top-level folder of the repository.
PREFIXED = re.compile(
    r"(?<![\w./-])((?:docs|tests|benchmarks|examples|python|rust|\.ci)/[\w./-]*\w)"
)
# A bare file name of the kinds the docs cite (outputs such as case.toml or fig7.png are not).
BARE = re.compile(r"(?<![\w./-])([\w-]+\.(?:md|py|rs))\b")
# A markdown link or image target.
LINK = re.compile(r"\]\(([^)\s#]+)")
# Folders a bare name is looked up in, besides the citing file's own.
BARE_SEARCH = [
    ROOT,
    DOCS,
    ROOT / "python" / "railcyc",
    *(ROOT / "python" / "railcyc" / layer for layer in ("case", "model", "run", "studies")),
    ROOT / "rust" / "src",
    *(ROOT / "rust" / "src" / layer for layer in ("track", "contact", "system", "integrate")),
    ROOT / "tests",
    ROOT / "benchmarks",
]

# The developers' reference shelf, which users never see: nothing may cite it.
SHELF = re.compile(
    r"\bshared/|\b(?:MODEL|CASE_FORMAT|ARCHITECTURE|STYLE)\.md\b|\bpaper_case\.md\b"
    r"|\breference/(?:contact|roughness|benchmarks)\.md\b"
)
# Paths on some developer's machine.
MACHINE_PATH = re.compile(r"(?<![\w.])/(?:work|home|Users)/\w")
# How the project was developed: "the issue", "the kernel issue's", "(issue: ...".
DEVELOPMENT = re.compile(
    r"\b(?:the|this|that|an?)\s+(?:\w+\s+)?issue(?:'s)?\b|\(issue\b|\bissue:", re.IGNORECASE
)


def _relative(path: Path) -> str:
    return str(path.relative_to(ROOT))


def _exists(name: str, citing: Path, search: list) -> bool:
    return any((folder / name).exists() for folder in [citing.parent, *search])


def _texts():
    for path in WALKED:
        yield path, path.read_text(encoding="utf-8")


def test_the_walk_finds_the_files_it_is_meant_to_read():
    names = {_relative(p) for p in WALKED}
    # one file of each kind: a walk that finds nothing would pass every test below
    for expected in (
        "README.md",
        "docs/model.md",
        "python/railcyc/case/__init__.py",
        "rust/src/lib.rs",
        "tests/conftest.py",
        "benchmarks/run.py",
    ):
        assert expected in names


def test_every_cited_path_exists():
    missing = []
    for path, text in _texts():
        if path == THIS_FILE:
            continue  # its patterns name paths in part
        for match in PREFIXED.finditer(text):
            name = match.group(1).rstrip(".")
            if not (ROOT / name).exists():
                missing.append(f"{_relative(path)}: {name}")
        for match in BARE.finditer(text):
            name = match.group(1)
            if not _exists(name, path, BARE_SEARCH):
                missing.append(f"{_relative(path)}: {name}")
        if path.suffix == ".md":
            for match in LINK.finditer(text):
                target = match.group(1)
                if "://" not in target and not (path.parent / target).exists():
                    missing.append(f"{_relative(path)}: link {target}")
    assert missing == []


def test_nothing_cites_the_reference_shelf_or_a_machine_path():
    found = []
    for path, text in _texts():
        if path == THIS_FILE:
            continue  # the patterns themselves
        for pattern in (SHELF, MACHINE_PATH):
            for match in pattern.finditer(text):
                line = text.count("\n", 0, match.start()) + 1
                found.append(f"{_relative(path)}:{line}: {match.group(0)}")
    assert found == []


def test_nothing_speaks_of_how_the_project_was_developed():
    found = []
    for path, text in _texts():
        if path == THIS_FILE:
            continue
        for match in DEVELOPMENT.finditer(text):
            line = text.count("\n", 0, match.start()) + 1
            found.append(f"{_relative(path)}:{line}: {match.group(0)}")
    assert found == []


def _user_pages() -> list:
    """The README and the site's pages a user reads to run railcyc: every page of the nav but
    those under "Model and validation" (the model and its checks, which quote measurements)."""
    import yaml

    def pages(entry) -> list:
        if isinstance(entry, str):
            return [entry]
        if isinstance(entry, list):
            return [p for e in entry for p in pages(e)]
        return [p for k, v in entry.items() if k != "Model and validation" for p in pages(v)]

    nav = yaml.safe_load((ROOT / "mkdocs.yml").read_text())["nav"]
    return [ROOT / "README.md"] + [DOCS / page for page in pages(nav)]


#: What belongs in the developers' measurement logs (benchmarks/), not in a user's page: a
#: commit hash, the build's settings, the lint steps of the CI.
DEVELOPER_TALK = re.compile(
    r"\b(?=[0-9a-f]*[0-9])(?=[0-9a-f]*[a-f])[0-9a-f]{7,40}\b"
    r"|\b(?:fat |thin )?LTO\b|codegen-units|target-cpu|\bclippy\b|\bruff\b|\bmypy\b"
    r"|cargo fmt"
)


def test_user_pages_carry_no_development_log():
    pages = _user_pages()
    # the walk reads the pages it is meant to: the README, a tutorial, the costs of a run
    assert {ROOT / "README.md", DOCS / "tutorials/sweep.md", DOCS / "performance.md"} <= set(pages)
    assert DOCS / "validation.md" not in pages
    found = []
    for path in pages:
        text = path.read_text(encoding="utf-8")
        for match in DEVELOPER_TALK.finditer(text):
            line = text.count("\n", 0, match.start()) + 1
            found.append(f"{_relative(path)}:{line}: {match.group(0)}")
    assert found == []


# --------------------------------------------------------------------------------------------
# Cited sections, items and headings exist


def _headings(path: Path) -> list:
    return [
        line.lstrip("#").strip() for line in path.read_text().splitlines() if line.startswith("#")
    ]


NUMBER_LIST = r"(\d+(?:\.\d+)?(?:\s*(?:,|-|and)\s*\d+(?:\.\d+)?)*)"
SECTION = re.compile(r"docs/model\.md,?\s+sections?\s+" + NUMBER_LIST)
ITEM = re.compile(r"docs/classical-checks\.md,?\s+items?\s+" + NUMBER_LIST)
QUOTED = re.compile(r"(docs/[\w-]+\.md),?\s+\"([^\"]+)\"")


def _numbers(listed: str) -> list:
    return re.findall(r"\d+(?:\.\d+)?", listed)


def test_cited_model_sections_and_check_items_exist():
    sections = {h.split(" ", 1)[0].rstrip(".") for h in _headings(DOCS / "model.md")}
    items = set(re.findall(r"^(\d+)\. ", (DOCS / "classical-checks.md").read_text(), re.M))
    # the numbering the code cites: sections 1-10 of the model, items 1-7 of the checks
    assert {str(n) for n in range(1, 11)} <= sections
    assert items == {str(n) for n in range(1, 8)}
    missing = []
    for path, text in _texts():
        for match in SECTION.finditer(text):
            missing += [
                f"{_relative(path)}: model.md section {n}"
                for n in _numbers(match.group(1))
                if n not in sections
            ]
        for match in ITEM.finditer(text):
            missing += [
                f"{_relative(path)}: classical-checks.md item {n}"
                for n in _numbers(match.group(1))
                if n not in items
            ]
        for match in QUOTED.finditer(text):
            # a heading quoted across a line break of a docstring or comment is the same heading
            doc, heading = ROOT / match.group(1), " ".join(match.group(2).split())
            if doc.exists() and not any(heading in h for h in _headings(doc)):
                missing.append(f"{_relative(path)}: {match.group(1)} heading {heading!r}")
    assert missing == []


def test_readme_links_every_project_doc():
    readme = (ROOT / "README.md").read_text()
    for doc in sorted(DOCS.rglob("*.md")):
        assert f"docs/{doc.relative_to(DOCS)}" in readme, doc.name


def test_the_site_has_every_page():
    # mkdocs builds only the pages of its nav (an omitted one is a warning, an error with
    # --strict); this check needs no mkdocs
    nav = (ROOT / "mkdocs.yml").read_text()
    for doc in sorted(DOCS.rglob("*.md")):
        assert f": {doc.relative_to(DOCS)}" in nav, doc.name


# --------------------------------------------------------------------------------------------
# docs/case-format.md lists what the code accepts and writes


def _case_format() -> str:
    return (DOCS / "case-format.md").read_text()


def _section(text: str, heading: str) -> str:
    """The text under the heading line ``heading`` up to the next heading of any level."""
    lines = text.splitlines()
    start = lines.index(heading) + 1
    end = next((i for i in range(start, len(lines)) if lines[i].startswith("#")), len(lines))
    return "\n".join(lines[start:end])


def _rows(section: str) -> dict:
    """First column (a backquoted key) -> the other cells, for every table row of a section."""
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("| `") and len(cells) >= 2:
            rows[cells[0].strip("`")] = cells[1:]
    return rows


def _value(cell: str):
    """A table cell's value as TOML reads it ("-" and words are None)."""
    text = cell.replace("`", "")
    for candidate in (text, text.split(",")[0], text.split(" ")[0]):
        try:
            return tomllib.loads(f"v = {candidate}")["v"]
        except tomllib.TOMLDecodeError:
            continue
    return None


def _same(a, b) -> bool:
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b))
    if isinstance(a, bool) or isinstance(b, bool) or isinstance(a, str) or isinstance(b, str):
        return a == b
    return math.isclose(float(a), float(b), rel_tol=1e-12)


def test_every_case_key_is_documented_with_its_preset_value():
    from railcyc.case import OPTIONAL_KEYS, PAPER_PRESET, TABLE_ARRAYS

    text = _case_format()
    problems = []
    declared: dict = {}
    for table, keys in PAPER_PRESET.items():
        declared.setdefault(f"### [{table}]", {}).update(keys)
    for table, key in OPTIONAL_KEYS:
        declared.setdefault(f"### [{table}]", {})[key] = None
    for (table, sub), keys in TABLE_ARRAYS.items():
        declared.setdefault(f"### [[{table}.{sub}]]", {}).update(dict.fromkeys(keys))
    for heading, keys in declared.items():
        rows = _rows(_section(text, heading))
        for key, preset in keys.items():
            if key not in rows:
                problems.append(f"{heading}: {key} is not documented")
            elif preset is not None and not _same(_value(rows[key][0]), preset):
                problems.append(
                    f"{heading}: {key} shows {rows[key][0]!r}, the preset has {preset!r}"
                )
        for key in set(rows) - set(keys):
            problems.append(f"{heading}: {key} is documented but the code has no such key")
    assert _rows(_section(text, "### Top level")).keys() == {"preset"}
    assert problems == []


def test_every_excitation_kind_and_default_is_documented():
    from railcyc.model.excitation import rail, wheel

    text = _case_format()
    for heading, keys_by_kind, defaults in (
        ("### [[excitation.rail]]", rail._RAIL_KEYS, rail.RAIL_DEFAULTS),
        ("### [[excitation.wheel]]", wheel._WHEEL_KEYS, wheel.WHEEL_DEFAULTS),
    ):
        rows = _rows(_section(text, heading))
        # columns: kind, default, unit / allowed, meaning
        assert set(re.findall(r'"(\w+)"', rows["kind"][2])) == set(keys_by_kind)
        for kind, keys in keys_by_kind.items():
            for key in keys:
                assert kind in rows[key][0] or rows[key][0] == "all", (heading, key)
        for key, default in defaults.items():
            assert _same(_value(rows[key][1]), default), (heading, key, rows[key][1])


def test_the_example_case_is_valid_and_shows_the_preset():
    from railcyc.case import PAPER_PRESET, resolve_case

    text = _case_format()
    block = re.search(r"```toml\n(.*?)```", text, re.S).group(1)
    user = tomllib.loads(block)
    resolve_case(user)  # every key in it is accepted
    for table, keys in PAPER_PRESET.items():
        for key, preset in keys.items():
            # the example is complete: every preset key at its preset value
            assert _same(user[table][key], preset), (table, key)


def test_every_output_channel_and_summary_key_is_documented(tmp_path):
    from railcyc.case import resolve_case
    from railcyc.run.runner import run_case

    # a small flexible-sleeper track that records every optional channel
    case = resolve_case(
        {
            "preset": "paper",
            "run": {"speed_m_per_s": 20.0, "duration_s": 0.002},
            "track": {"bays": 8},
            "rail": {"modes_vertical": 8, "modes_lateral": 4, "modes_torsion": 4},
            "sleeper": {"model": "flexible", "modes": 4},
            "contact": {"tangential": "none"},
            "output": {
                "sleeper_moment": [[3, 0.0]],
                "ballast_force": [3],
                "pad_force": [3],
                "rail_bending": [3],
            },
        }
    )
    summary = run_case(case, tmp_path / "run", progress=False)
    from railcyc.run.output import load_series

    series = load_series(tmp_path / "run")
    text = _case_format()
    channels = _rows(_section(text, "### Channels"))
    # the contact geometry's channels come with the wheel and rail profiles alone
    # (test_profiled_contact runs them)
    from railcyc.run.simulate import GEOMETRY_CHANNELS

    with_profiles = {*GEOMETRY_CHANNELS, "y_over_q"}
    assert with_profiles <= set(channels)
    assert set(series) == set(channels) - with_profiles
    for name, values in series.items():
        # the documented shape, "(n_t, n_wheels)", has as many axes as the array
        axes = [a for a in channels[name][0].strip("()").split(",") if a.strip()]
        assert len(axes) == values.ndim, name
    documented = _rows(_section(text, "### summary.json"))
    assert set(summary) <= set(documented)
    outputs = _section(text, "## Outputs of a run")
    for name in (
        "chunks/chunk_NNNNNN.npz",
        "series.npz",
        "series.nc",
        "summary.json",
        "case.toml",
        "contact_force.png",
    ):
        assert f"`{name}`" in outputs


def test_sweep_keys_are_documented():
    from railcyc.studies.sweep import SWEEP_KEYS

    rows = _rows(_section(_case_format(), "## Sweep files"))
    assert set(rows) == set(SWEEP_KEYS)


# --------------------------------------------------------------------------------------------
# Tables of the docs are the code's numbers


def test_paper_case_zone_table_is_the_code_s_zones():
    from railcyc.case import PAPER_PRESET
    from railcyc.model.sleeper import BALLAST_DISTRIBUTIONS, ballast_zones

    length = PAPER_PRESET["sleeper"]["length_m"]
    total = PAPER_PRESET["ballast"]["vertical_stiffness_n_per_m"]
    section = _section((DOCS / "paper-case.md").read_text(), "## Ballast zone types a-f")
    rows = {}
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 4 and cells[0] in BALLAST_DISTRIBUTIONS:
            rows[cells[0]] = cells
    assert set(rows) == set(BALLAST_DISTRIBUTIONS)
    for name, cells in rows.items():
        ((start, end),) = ballast_zones(name, length)
        numbers = [float(v) for v in re.findall(r"\d+(?:\.\d+)?", cells[1])]
        assert numbers[:2] == pytest.approx([start, end], abs=5e-3)  # printed to 0.01 m
        per_length = float(cells[3].split()[0]) * 1e6
        # printed to 0.1 MN/m^2
        assert per_length == pytest.approx(total / (2.0 * (end - start)), abs=0.05e6)


def test_the_zone_figure_command_draws_the_committed_figure(tmp_path, capsys):
    from railcyc.cli import main

    assert (DOCS / "ballast_zones.png").exists()
    assert main(["zones", "--out", str(tmp_path)]) == 0
    printed = capsys.readouterr().out
    assert (tmp_path / "ballast_zones.png").stat().st_size > 10_000  # a drawn figure, not empty
    assert "type d: supported 0.45-1.05 m" in printed


def _table_rows(section: str) -> list:
    rows = []
    for line in section.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if re.fullmatch(r"\d+(\.\d+)?", cells[0] if cells else ""):
            rows.append(cells)
    return rows


def test_contact_doc_kalker_table_is_the_kernel_s_table():
    from railcyc.model.contact import kalker_coefficients

    text = (DOCS / "contact.md").read_text()
    halves = re.split(r"`a > b`", _section(text, "## Kalker's linear-theory coefficients"))
    assert len(halves) == 2
    checked = 0
    for half, a_less_than_b in zip(halves, (True, False)):
        for cells in _table_rows(half):
            g = float(cells[0])
            a, b = (g, 1.0) if a_less_than_b else (1.0, g)
            for column, nu in enumerate((0.0, 0.25, 0.5)):
                code = kalker_coefficients(
                    semi_axis_rolling_m=a, semi_axis_lateral_m=b, poisson_ratio=nu
                )
                for k in range(3):
                    printed = cells[1 + k].split(" / ")[column]
                    # half a unit in the last printed digit
                    digits = len(printed.split(".")[1]) if "." in printed else 0
                    assert code[k] == pytest.approx(float(printed), abs=0.5 * 10.0**-digits)
                    checked += 1
    assert checked == 19 * 3 * 3  # every cell of both halves


def test_roughness_doc_table_is_the_code_s_limit():
    from railcyc.model.excitation import ISO3095_LIMIT

    rows = _table_rows(
        _section((DOCS / "roughness.md").read_text(), "## The EN ISO 3095:2013 limit")
    )
    printed = {float(c[0]): float(c[1]) for c in rows}
    # the "2000 ... 400" row stands for the nine longest bands
    printed.update({mm: 17.1 for mm in (2000, 1600, 1250, 1000, 800, 630, 500, 400)})
    assert {round(w * 1e3, 2): level for w, level in ISO3095_LIMIT} == printed

"""The README and docs/*.md as a reader meets them: links resolve inside the repository, every
markdown table the project writes keeps its columns, and the install text is true to pyproject."""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").rglob("*.md"))
# Pages and images tools/docs_hooks.py generates into the site at build time (not files of the repository).
GENERATED = ("docs/robots/", "docs/api/", "docs/cli.md", "docs/pretrained/")
PAGES = [README, *DOCS]
LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def prose(text: str) -> str:
    """``text`` without fenced code blocks and inline code (links there are not links)."""
    text = re.sub(r"^```.*?^```", "", text, flags=re.S | re.M)
    return re.sub(r"`[^`\n]*`", "", text)


def anchors(text: str) -> set[str]:
    """GitHub's heading anchors: lower case, punctuation dropped, spaces as hyphens."""
    found = set()
    for heading in re.findall(r"^#+\s+(.*)$", prose(text), flags=re.M):
        slug = re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")
        found.add(slug)
    return found


def relative_links(page: Path) -> list[str]:
    return [t for t in LINK.findall(prose(page.read_text())) if not re.match(r"^[a-z][a-z0-9+.-]*:", t)]


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_every_relative_link_resolves_to_a_file_in_the_repository(page):
    for target in relative_links(page):
        path_part, _, anchor = target.partition("#")
        resolved = (page.parent / path_part).resolve() if path_part else page
        assert resolved.is_relative_to(ROOT), f"{page.name}: {target} points outside the repository"
        if str(resolved.relative_to(ROOT)).startswith(GENERATED):
            continue
        assert resolved.exists(), f"{page.name}: {target} does not exist"
        if anchor and resolved.suffix == ".md":
            assert anchor in anchors(resolved.read_text()), f"{page.name}: no heading for #{anchor} in {resolved.name}"


def test_the_link_check_can_fail(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("See [math](../shared/docs/math.md) and `[code](not/a/link.md)` and [web](https://example.org).\n")
    assert relative_links(page) == ["../shared/docs/math.md"]


def split_row(line: str) -> list[str]:
    """The cells of a table line, split at the pipes that are not escaped as ``\\|``."""
    return [cell.strip() for cell in re.split(r"(?<!\\)\|", line.strip().removeprefix("|").removesuffix("|"))]


def table_rows(text: str) -> list[list[list[str]]]:
    """Every pipe table of ``text`` outside code blocks, as GitHub finds them: a line of cells
    followed by a |---| delimiter row, then the lines starting with "|" below. Each table is a
    list of rows of cells (the delimiter row included)."""
    lines = re.sub(r"^ *```.*?^ *```", "", text, flags=re.S | re.M).splitlines()
    tables, i = [], 0
    while i < len(lines) - 1:
        if lines[i].startswith("|") and re.fullmatch(r"\|?(\s*:?-+:?\s*\|)+\s*:?-*:?\s*", lines[i + 1]):
            j = i + 2
            while j < len(lines) and lines[j].startswith("|"):
                j += 1
            tables.append([split_row(line) for line in lines[i:j]])
            i = j
        else:
            i += 1
    return tables


def assert_tables_keep_their_columns(text: str, where: str) -> int:
    tables = table_rows(text)
    for table in tables:
        header = table[0]
        for row in table[1:]:
            assert len(row) == len(header), f"{where}: {len(row)} cells under a header of {len(header)}: {row}"
    return len(tables)


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_every_committed_table_has_the_headers_number_of_cells(page):
    assert_tables_keep_their_columns(page.read_text(), page.name)


def test_the_written_tables_escape_a_pipe_in_a_cell():
    from baselines import benchmark, reproduce

    claims = [reproduce.Claim("(2,0)", "dynamic", "peak", "0.16 m", "peak |y error| 0.159 m", False, "a |b| c")]
    assert assert_tables_keep_their_columns(reproduce.render(claims), "reproduce.render") == 1
    assert "peak \\|y error\\| 0.159 m" in reproduce.render(claims)
    rows = [{"robot": "r", "scenario": "a|b", "controller": "c", "rms_position_error": 0.1, "rms_heading_error": 0.2}]
    assert assert_tables_keep_their_columns(benchmark.render_leaderboard(rows), "leaderboard") == 2
    with pytest.raises(AssertionError):  # the check itself catches an unescaped pipe
        assert_tables_keep_their_columns("| a | b |\n|---|---|\n| peak |y| | 1 |\n", "broken")


def test_the_site_includes_the_generated_reproduction_table_from_its_file():
    generated = (ROOT / "docs" / "reproduction.md").read_text().strip()
    assert generated.startswith("| robot | law | claim |")
    assert '--8<-- "docs/reproduction.md"' in (ROOT / "docs" / "report.md").read_text()


def pyproject_list(key: str) -> list[str]:
    """The list assigned to ``key`` in pyproject.toml (``key = [...]`` on one line; no tomllib on 3.10)."""
    match = re.search(rf"^{re.escape(key)} = (\[.*\])$", (ROOT / "pyproject.toml").read_text(), flags=re.M)
    assert match, f"pyproject.toml has no one-line list {key} = [...]"
    return ast.literal_eval(match.group(1))


def test_the_readme_cpu_torch_command_installs_the_pinned_version():
    pins = [dep for dep in pyproject_list("rl") if dep.startswith("torch")]
    assert pins == ["torch==2.13.0"]
    text = README.read_text()
    assert f"pip install {pins[0]} --index-url https://download.pytorch.org/whl/cpu" in text
    assert "CUDA build" in text


def test_the_readme_says_how_to_run_the_installed_command():
    text = README.read_text()
    assert "source .venv/bin/activate" in text and "`.venv/bin/mobile-envs ...`" in text
    setup = text.index("## Set-up: two commands")
    for block in re.finditer(r"```bash\n(.*?)```", text, re.S):
        bare = [line for line in block.group(1).splitlines() if line.startswith("mobile-envs ")]
        if bare:  # a block of bare commands comes after the activation note and says so above it
            assert block.start() > text.index("source .venv/bin/activate") > setup
            assert "activated venv" in text[max(0, block.start() - 200) : block.start()]


def test_the_readme_names_every_package_of_the_distribution():
    include = pyproject_list("include")
    packages = [name.rstrip("*") for name in include]
    assert packages == ["mobile_envs", "agents", "baselines"]
    section = (ROOT / "docs" / "getting-started.md").read_text().split("**One distribution, three packages.**")[1]
    section = section.split("\n\n## ")[0]
    assert "distribution `mobile-envs`" in section
    assert 'name = "mobile-envs"' in (ROOT / "pyproject.toml").read_text()
    for name in packages:
        assert f"| `{name}` |" in section


def path_spans(page: Path) -> list[str]:
    """Inline-code spans that name a file by a relative path with a folder (`docs/math.md`)."""
    text = re.sub(r"^ *```.*?^ *```", "", page.read_text(), flags=re.S | re.M)
    spans = re.findall(r"`([^`\n]+)`", text)
    return [s for s in spans if re.fullmatch(r"[\w.-]*/[\w./-]+\.(md|py|yml|png|json|csv|toml|txt)", s)]


@pytest.mark.parametrize("page", PAGES, ids=[str(p.relative_to(ROOT)) for p in PAGES])
def test_every_file_path_in_code_names_a_file_in_the_repository(page):
    for span in path_spans(page):
        candidates = [(ROOT / span).resolve(), (page.parent / span).resolve()]
        inside = [path for path in candidates if path.is_relative_to(ROOT) and path.exists()]
        assert inside, f"{page.name}: `{span}` is not a file of the repository"


def test_the_path_check_can_fail(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("The equations are those of `../shared/docs/math.md`; see `evaluations.csv`.\n")
    assert path_spans(page) == ["../shared/docs/math.md"]

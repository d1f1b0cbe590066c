"""mkdocs hooks (``hooks:`` in mkdocs.yml): the pages that are generated at build time, so they cannot go stale.

- ``robots/index.md`` and one page per registered robot (``mobile_envs.ENV_IDS``): its wheel table,
  a frame rendered by the env's own ``rgb_array`` renderer (pygame, saved as PNG) after a short
  run of the first law that drives it, and its observation and action tables, all read from
  the env (``observation_space``, ``action_space``, ``observation_names`` and the robot's
  protocol), none typed by hand;
- ``cli.md``: every ``mobile-envs`` command's ``--help``, from ``baselines.cli.build_parser()``;
- ``api/<package>.md``: one mkdocstrings block per module found in the source tree, so a module
  that is added, moved or renamed is documented without editing this file.

``on_config`` puts the generated pages into the navigation; ``on_files`` adds them as files.
"""

from __future__ import annotations

import argparse
import io
import logging
import os
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]


def use_this_checkout() -> None:
    """Import this checkout's packages, not another installed copy (the ``mkdocs`` script's path starts at
    its venv's bin/, and mkdocs restores ``sys.path`` after loading this module, so this runs in on_config)."""
    if str(ROOT) not in sys.path[:1]:
        sys.path.insert(0, str(ROOT))
PACKAGES = ("mobile_envs", "agents", "baselines")
FRAME_STEPS = 300  # 3 s at dt = 0.01 s: enough of the trace to see the robot follow the reference


class DocstringBrackets(logging.Filter):
    """autorefs reads ``a[i][j]`` in a docstring's equation as a reference link; such a miss is not a
    broken link of the site, so it is logged as INFO (a miss in a page of docs/ stays a warning)."""

    def filter(self, record: logging.LogRecord) -> bool:
        message = record.getMessage()
        if "Could not find cross-reference target" in message and ".py:" in message:
            record.levelno, record.levelname = logging.INFO, "INFO"
        return True


logging.getLogger("mkdocs.plugins.mkdocs_autorefs._internal.plugin").addFilter(DocstringBrackets())


# -- robots ------------------------------------------------------------------------------------------


def robot_ids() -> list[str]:
    """The registered env ids, in the package's order (the registry's, once it has one)."""
    import mobile_envs

    return list(mobile_envs.ENV_IDS)


def robot_slug(env_id: str) -> str:
    """``mobile_envs/DiffDrive-v0`` → ``diffdrive``: the page's file name."""
    return env_id.split("/")[-1].removesuffix("-v0").lower()


def wheel_table_of(env: Any) -> Any:
    """The robot's wheel table, read from its nominal parameters or its robot object.

    The hand-written (2,0) and (1,1) models have no table of their own yet; theirs is the canonical
    table of their Campion type (the same constraints, ``mobile_envs.wheels.CANONICAL_TABLES``).
    """
    import mobile_envs
    from mobile_envs.wheels import CANONICAL_TABLES

    unwrapped = env.unwrapped
    for owner in (unwrapped.nominal_params, getattr(unwrapped.task, "robot", None), unwrapped):
        table = getattr(owner, "table", None) or getattr(owner, "wheel_table", None)
        if table is not None:
            return table
    return CANONICAL_TABLES[mobile_envs.ROBOT_TYPES[unwrapped.robot]]()


def robot_object(env: Any) -> Any:
    """The robot protocol object (action names and units)."""
    unwrapped = env.unwrapped
    robot = getattr(unwrapped.task, "robot", None) or unwrapped.robot
    if isinstance(robot, str):
        from mobile_envs.robots import ROBOTS

        robot = ROBOTS[robot]
    return robot


def robot_name(env: Any) -> str:
    """The robot's registry name (``steer_castor``), read from the robot object the env steps."""
    return robot_object(env).name


def number(value: float) -> str:
    """A table cell: short, with the sign of a negative value, π multiples written as such."""
    import math

    for k in (-1, 1, -0.5, 0.5, 2 / 3, 4 / 3, -2 / 3):
        if value != 0 and abs(value - k * math.pi) < 1e-9:
            return {-1: "−π", 1: "π", -0.5: "−π/2", 0.5: "π/2", 2 / 3: "2π/3", 4 / 3: "4π/3", -2 / 3: "−2π/3"}[k]
    return f"{value:.4g}".replace("-", "−")


def markdown_table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines)


def render_frame(env_id: str) -> bytes:
    """A PNG of the env's ``rgb_array`` frame after ``FRAME_STEPS`` steps of the first law that drives it."""
    os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
    os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
    import gymnasium as gym
    import pygame

    from agents import controllers_for, make_controller

    env = gym.make(env_id, render_mode="rgb_array")
    try:
        laws = controllers_for(robot_name(env))
        law = "lyapunov" if "lyapunov" in laws else laws[0]
        controller = make_controller(law, env)
        obs, _ = env.reset(seed=0)
        state, start = None, True
        for _ in range(FRAME_STEPS):
            action, state = controller.predict(obs, state=state, episode_start=start, deterministic=True)
            obs, _, terminated, truncated, _ = env.step(action)
            start = False
            if terminated or truncated:
                break
        frame = env.render()
    finally:
        env.close()
    surface = pygame.surfarray.make_surface(frame.swapaxes(0, 1))
    buffer = io.BytesIO()
    pygame.image.save(surface, buffer, "frame.png")
    return buffer.getvalue()


def description(env: Any) -> str:
    """The env's description: the first line and the Description section of ``mobile_envs.describe.describe``
    where the package has it, else the first paragraph of the env class's docstring."""
    try:
        from mobile_envs.describe import describe
    except ImportError:
        return " ".join((env.unwrapped.__class__.__doc__ or "").strip().split("\n\n")[0].split())
    text = describe(robot_name(env))
    first = text.strip().splitlines()[0].replace("(docs/math.md)", "([the equations](../math.md))")
    section = text.split("## Description", 1)[1].split("## ", 1)[0] if "## Description" in text else ""
    return f"{first}\n\n{' '.join(section.split())}".strip()


DESCRIBED = ("Rewards", "Starting State", "Episode End", "Arguments", "Version History")
"""The sections of ``mobile_envs.describe.describe`` a robot page shows (it builds its own tables)."""


def described_sections(env: Any) -> str:
    """``DESCRIBED``'s sections of ``describe(robot)`` as markdown (doctest lines as a code block);
    empty where the package has no ``mobile_envs.describe``."""
    import textwrap

    try:
        from mobile_envs.describe import describe
    except ImportError:
        return ""
    parts = describe(robot_name(env)).split("## ")[1:]
    out = []
    for part in parts:
        title, _, body = part.partition("\n")
        if title.strip() not in DESCRIBED:
            continue
        lines, code = [], []
        for line in textwrap.dedent(body).strip().splitlines():
            if line.startswith(">>> "):
                code.append(line.removeprefix(">>> "))
                continue
            if code:
                lines += ["```python", *code, "```", ""]
                code = []
            lines.append(line)
        if code:
            lines += ["```python", *code, "```"]
        out += [f"## {title.strip()}", "", *lines, ""]
    return "\n".join(out)


def robot_page(env_id: str) -> tuple[str, str]:
    """(title, markdown) of one robot's page."""
    import gymnasium as gym
    import numpy as np

    import mobile_envs  # noqa: F401  (registers the ids)

    env = gym.make(env_id)
    unwrapped = env.unwrapped
    table = wheel_table_of(env)
    robot = robot_object(env)
    characteristics = table.characteristics
    kind = characteristics.robot_type
    title = f"({kind[0]},{kind[1]}) {env_id.split('/')[-1]}"
    fields = ("name", "kind", "ell", "alpha", "beta", "gamma", "d", "radius")
    rows = []
    for wheel in table.wheels:
        row = [number(v) if isinstance(v, float) else str(v) for v in (getattr(wheel, f) for f in fields)]
        actuated = [word for word, flag in (("driven", wheel.driven), ("steered", wheel.steered)) if flag]
        rows.append([*row, ", ".join(actuated) or "passive"])
    wheels = markdown_table(["wheel", "kind", "ℓ [m]", "α [rad]", "β [rad]", "γ [rad]", "d [m]", "r [m]", "actuated"],
                            rows)  # fmt: skip
    names = list(unwrapped.observation_names)
    layout = getattr(unwrapped, "observation_layout", None)
    if layout is None:
        from mobile_envs.observation import ObservationLayout

        layout = ObservationLayout(robot)
    units = list(layout.units)
    low, high = env.observation_space.low, env.observation_space.high
    observation = markdown_table(
        ["num", "name", "unit", "min", "max"],
        [[str(i), f"`{name}`", unit, number(float(low[i])), number(float(high[i]))]
         for i, (name, unit) in enumerate(zip(names, units, strict=True))],
    )  # fmt: skip
    a_low, a_high = env.action_space.low, env.action_space.high
    action = markdown_table(
        ["num", "name", "unit", "min", "max"],
        [[str(i), f"`{name}`", unit, number(float(a_low[i])), number(float(a_high[i]))]
         for i, (name, unit) in enumerate(zip(robot.action_names, robot.action_units, strict=True))],
    )  # fmt: skip
    slug = robot_slug(env_id)
    doc = description(env)
    sections = described_sections(env)
    env.close()
    text = f"""---
hide:
  - toc
---

# {title}

{doc}

```python
import gymnasium as gym
import mobile_envs  # registers the ids

env = gym.make("{env_id}")
obs, info = env.reset(seed=0)  # obs.shape == {tuple(int(n) for n in env.observation_space.shape)}
```

Campion's type (δ_m, δ_s) = ({kind[0]}, {kind[1]}): degree of mobility {kind[0]}, degree of steerability {kind[1]}
(the wheel parametrisation and the posture model are in [the equations](../math.md)).
{"Its table's name: " + repr(table.name) + "." if getattr(table, "name", "") else ""}

## Wheel table

{wheels}

Angles as in [the equations](../math.md): the wheel centre at distance ℓ and angle α from O_m in the
robot frame, β the wheel plane's angle (its initial value for a steered wheel or castor), γ the
wheel's orientation convention, d the castor offset.

## A frame

![{env_id} after {FRAME_STEPS} steps]({slug}.png)

`gym.make("{env_id}", render_mode="rgb_array")`, `reset(seed=0)`, then {FRAME_STEPS} steps of the Lyapunov law
(or the first law that drives it), rendered by the env's own `render()`.

## Observation ({len(names)} floats, robot frame)

{observation}

## Action ({int(np.prod(env.action_space.shape))} floats)

{action}

{sections}"""
    return title, text


def robots_index(pages: list[tuple[str, str, str]]) -> str:
    rows = [[f"[{title}]({slug}.md)", f"`{env_id}`"] for env_id, slug, title in pages]
    intro = "One page per registered env id (`mobile_envs.ENV_IDS`), generated from the env at build time."
    return f"# Robots\n\n{intro}\n\n{markdown_table(['robot', 'env id'], rows)}\n"


# -- CLI reference -----------------------------------------------------------------------------------


def cli_page() -> str:
    """Every sub-command's ``--help`` as argparse prints it (78 columns)."""
    os.environ["COLUMNS"] = "78"  # the code block's width in the content column
    from baselines.cli import build_parser

    parser = build_parser()
    sections = [
        "# Command-line reference",
        "",
        "Generated at build time from `baselines.cli.build_parser()`: what `mobile-envs --help` and "
        "`mobile-envs COMMAND --help` print.",
        "",
        "```text",
        parser.format_help().rstrip(),
        "```",
    ]
    subparsers = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for name, sub in subparsers.choices.items():
        sections += ["", f"## `mobile-envs {name}`", "", "```text", sub.format_help().rstrip(), "```"]
    return "\n".join(sections) + "\n"


# -- API reference -----------------------------------------------------------------------------------


def modules_of(package: str) -> list[str]:
    """The dotted names of ``package``'s modules (its ``__init__`` first), from the source tree."""
    base = ROOT / package
    names = []
    for path in sorted(base.rglob("*.py")):
        relative = path.relative_to(ROOT).with_suffix("")
        parts = list(relative.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        elif parts[-1].startswith("_"):
            continue
        names.append(".".join(parts))
    return sorted(set(names), key=lambda name: (name.count("."), name))


def summary(module: str) -> str:
    """The first line of ``module``'s docstring, read from its source (nothing is imported)."""
    import ast

    parts = module.split(".")
    path = ROOT.joinpath(*parts).with_suffix(".py")
    if not path.exists():
        path = ROOT.joinpath(*parts, "__init__.py")
    doc = ast.get_docstring(ast.parse(path.read_text())) or ""
    return doc.strip().splitlines()[0].replace("|", "\\|") if doc.strip() else ""


def api_page(package: str) -> str:
    rows = [[f"`{module}`", summary(module)] for module in modules_of(package)]
    blocks = [f"# `{package}`", "", "Generated from the docstrings (mkdocstrings); one section per module.", "",
              markdown_table(["module", "what it is"], rows), ""]  # fmt: skip
    for module in modules_of(package):
        blocks += [f"::: {module}", "    options:", "      heading_level: 2", "      show_root_full_path: true", ""]
    return "\n".join(blocks)


# -- mkdocs events -----------------------------------------------------------------------------------


def generated_pages() -> dict[str, str | bytes]:
    pages: dict[str, str | bytes] = {}
    index = []
    for env_id in robot_ids():
        slug = robot_slug(env_id)
        title, text = robot_page(env_id)
        pages[f"robots/{slug}.md"] = text
        pages[f"robots/{slug}.png"] = render_frame(env_id)
        index.append((env_id, slug, title))
    pages["robots/index.md"] = robots_index(index)
    for figure in sorted((ROOT / "baselines" / "pretrained").glob("*.png")):  # the shipped agents' training curves
        pages[f"pretrained/{figure.name}"] = figure.read_bytes()
    pages["cli.md"] = cli_page()
    for package in PACKAGES:
        pages[f"api/{package}.md"] = api_page(package)
    return pages


_PAGES: dict[str, str | bytes] = {}


def on_config(config: Any) -> Any:
    """Generate the pages once and put them into the nav where it says ``robots/index.md`` and ``api/index.md``."""
    use_this_checkout()
    _PAGES.clear()
    _PAGES.update(generated_pages())
    robots = ["robots/index.md"] + [
        {next(line for line in text.splitlines() if line.startswith("# ")).removeprefix("# "): path}
        for path, text in _PAGES.items()
        if path.startswith("robots/") and path.endswith(".md") and path != "robots/index.md"
    ]
    api = [{f"{package}": f"api/{package}.md"} for package in PACKAGES]

    def expand(entries: list[Any]) -> list[Any]:
        out = []
        for entry in entries:
            if isinstance(entry, dict):
                ((key, value),) = entry.items()
                if value == "robots/index.md":
                    value = robots
                elif value == "api/index.md":
                    value = api
                elif isinstance(value, list):
                    value = expand(value)
                entry = {key: value}
            out.append(entry)
        return out

    config["nav"] = expand(config["nav"])
    return config


def headline_table() -> str:
    """The README's results table (``tools/readme_table.py``), with links relative to the site's landing page."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("readme_table", ROOT / "tools" / "readme_table.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.headline_table(module.load_metrics(), link="benchmark/leaderboard.md")


WIDE_PAGES = ("benchmark/leaderboard.md", "robustness/robustness.md", "report.md")
"""Pages of wide tables, written by the commands (no front matter of their own): shown without the right-hand TOC."""


def on_page_markdown(markdown: str, page: Any, config: Any, files: Any) -> str:
    """The landing page's ``<!-- headline-table -->`` becomes the generated results table; ``WIDE_PAGES``
    hide the table of contents, so their tables get the column's full width."""
    if page.file.src_uri in WIDE_PAGES:
        page.meta.setdefault("hide", []).append("toc")
    if "<!-- headline-table -->" in markdown:
        markdown = markdown.replace("<!-- headline-table -->", headline_table())
    return markdown


def on_files(files: Any, config: Any) -> Any:
    from mkdocs.structure.files import File

    for path, content in _PAGES.items():
        files.append(File.generated(config, path, content=content))
    return files

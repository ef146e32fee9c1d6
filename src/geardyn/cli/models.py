"""``geardyn models``: the models ``--model`` takes, with their states and parameters."""

from __future__ import annotations

import json

from geardyn import models
from geardyn.cli.common import number


def add_parser(sub) -> None:
    cmd = sub.add_parser("models")
    cmd.add_argument("--json", action="store_true", help="print one JSON object instead of the table")
    cmd.set_defaults(run=_cmd_models)


def _cmd_models(args) -> int:
    described = [m.describe() for m in models.registry()]
    if args.json:
        print(json.dumps({"models": described}))
    else:
        print("\n\n".join(model_table(d) for d in described))
    return 0


def model_table(d: dict) -> str:
    """One model as text: its name, states, switching surfaces and parameters with defaults."""
    lines = [f"{d['name']}   {d['description']}",
             f"  states      {', '.join(d['states'])}   (contact coordinate {d['contact']}, "
             f"section record {d['section']})"]
    for s in d["surfaces"]:
        lines.append(f"  surface     {s['component']} = +-{s['clearance']} ({s['description']})")
    lines.append(f"  map axes    {' and '.join(d['default_axes'])} by default; load {d['load']}")
    lines.append("  parameters")
    width = max(len(p["name"]) for p in d["parameters"])
    for p in d["parameters"]:
        lines.append(f"    {p['name']:<{width}}  {number(p['default']):<12}  {p['description']}")
    return "\n".join(lines)

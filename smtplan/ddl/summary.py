"""The summary ``smtplan check`` prints: what a domain declares, as JSON-able data or as text.

:func:`summary_dict` is the contract (``smtplan check --json``); :func:`summary_text` renders
the same facts for a person.  Lines refer to the domain file, so a user can find each element.
"""

from __future__ import annotations

from typing import Any

from smtplan.core.errors import Diagnostic, SourcePos
from smtplan.core.norms import number_json
from smtplan.core.refs import Role
from smtplan.ddl.model import Domain

__all__ = ["summary_dict", "summary_text"]

_ROLE_ORDER = (Role.SENSOR, Role.CONTEXT, Role.ACTUATOR, Role.UNDECLARED)


def _line(pos: SourcePos | None) -> int | None:
    """Return the line of a position (None when the element has no position)."""
    return pos.line if pos is not None else None


def _diagnostic(d: Diagnostic) -> dict[str, Any]:
    """Return a diagnostic as JSON-able data."""
    return {
        "severity": d.severity.value,
        "message": d.message,
        "line": _line(d.pos),
        "col": d.pos.col if d.pos is not None else None,
    }


def summary_dict(domain: Domain) -> dict[str, Any]:
    """Return the summary of ``domain`` as plain, JSON-able data.

    Returns
    -------
    dict
        ``name``, ``source``; ``variables``: per role (``sensor``, ``context``, ``actuator``,
        ``undeclared``) a list of ``{"name", "values", "declared_values", "line"}`` (``values``
        are the declared ones, else those the domain uses); ``operators``: ``{"index", "kind",
        "head", "requirements", "effects", "constraints", "resources", "line"}`` (counts);
        ``resources``, ``properties``, ``costs``, ``norms``, ``timelines_to_show``;
        ``ignored``: ``{"keyword", "line"}``; ``warnings``: ``{"severity", "message", "line",
        "col"}``; ``counts``: totals of operators, requirements, constraints, resources,
        variables and norms.
    """
    variables: dict[str, list[dict[str, Any]]] = {role.value: [] for role in _ROLE_ORDER}
    for name in domain.variable_names:
        var = domain.variable(name)
        variables[domain.role(name).value].append(
            {
                "name": name,
                "values": list(domain.values_of(name)),
                "declared_values": var is not None and var.values is not None,
                "line": _line(var.pos) if var is not None else None,
            }
        )
    operators = [
        {
            "index": op.index,
            "kind": op.kind,
            "head": str(op.head),
            "requirements": len(op.preconditions),
            "effects": len(op.effects),
            "constraints": len(op.constraints),
            "resources": len(op.resources),
            "line": _line(op.pos),
        }
        for op in domain.operators
    ]
    norms = [
        {
            "name": n.name,
            "context": str(n.context),
            "scope": str(n.scope) if n.scope is not None else None,
            "forbidden": [str(p) for p in n.forbidden],
            "obliged": [str(p) for p in n.obliged],
            "constraints": [str(c) for c in n.constraints],
            "weight": number_json(n.weight),
            "hard": n.hard,
            "line": _line(n.pos),
        }
        for n in domain.norms
    ]
    return {
        "name": domain.name,
        "source": domain.source,
        "variables": variables,
        "operators": operators,
        "resources": [
            {"name": r.name, "capacity": r.capacity, "line": _line(r.pos)} for r in domain.resources
        ],
        "properties": [
            {"value": str(p.ref), "attributes": dict(p.attributes), "line": _line(p.pos)}
            for p in domain.properties
        ],
        "costs": [
            {"value": str(c.ref), "cost": number_json(c.cost), "line": _line(c.pos)}
            for c in domain.costs
        ],
        "norms": norms,
        "timelines_to_show": list(domain.timelines_to_show),
        "ignored": [{"keyword": kw, "line": _line(pos)} for kw, pos in domain.ignored],
        "warnings": [_diagnostic(d) for d in domain.diagnostics],
        "counts": {
            "operators": len(domain.operators),
            "requirements": sum(len(op.requirements) for op in domain.operators),
            "constraints": sum(len(op.constraints) for op in domain.operators),
            "resources": len(domain.resources),
            "variables": len(domain.variable_names),
            "norms": len(domain.norms),
        },
    }


def summary_text(domain: Domain) -> str:
    """Return the summary of ``domain`` as readable text (the facts of :func:`summary_dict`)."""
    data = summary_dict(domain)
    counts = data["counts"]
    out = [
        f"domain {data['name']} ({data['source']}): {counts['operators']} operators, "
        f"{counts['requirements']} requirements, {counts['constraints']} constraints, "
        f"{counts['resources']} resources, {counts['norms']} norms"
    ]
    titles = {
        "sensor": "sensors",
        "context": "context variables",
        "actuator": "actuators",
        "undeclared": "undeclared variables",
    }
    for role, entries in data["variables"].items():
        if not entries:
            continue
        out.append(f"{titles[role]}:")
        for v in entries:
            values = ", ".join(v["values"]) or "(no values)"
            declared = "" if v["declared_values"] else " (values as used; none declared)"
            out.append(f"  {v['name']}: {values}{declared}")
    if data["operators"]:
        out.append("operators:")
        for op in data["operators"]:
            parts = [f"{op['requirements']} req"]
            if op["effects"]:
                parts.append(f"{op['effects']} eff")
            parts.append(f"{op['constraints']} con")
            if op["resources"]:
                parts.append(f"{op['resources']} res")
            out.append(
                f"  {op['index']:>3} {op['head']} [{op['kind']}, {', '.join(parts)}] "
                f"line {op['line']}"
            )
    if data["resources"]:
        out.append("resources:")
        out.extend(f"  {r['name']}: capacity {r['capacity']}" for r in data["resources"])
    if data["properties"]:
        out.append("properties:")
        for p in data["properties"]:
            attrs = ", ".join(f"{a}={v}" for a, v in p["attributes"].items())
            out.append(f"  {p['value']}: {attrs}")
    if data["costs"]:
        out.append("costs:")
        out.extend(f"  {c['value']}: {c['cost']}" for c in data["costs"])
    if data["norms"]:
        out.append("norms:")
        for n in data["norms"]:
            kind = "hard" if n["hard"] else f"soft, weight {n['weight']}"
            parts = [f"context {n['context']}"]
            if n["scope"]:
                parts.append(f"scope {n['scope']}")
            if n["forbidden"]:
                parts.append(f"forbids {' '.join(n['forbidden'])}")
            if n["obliged"]:
                parts.append(f"obliges {' '.join(n['obliged'])}")
            parts.extend(n["constraints"])
            out.append(f"  {n['name']} ({kind}): {'; '.join(parts)}")
    if data["ignored"]:
        shown = ", ".join(f"{i['keyword']} (line {i['line']})" for i in data["ignored"])
        out.append(f"ignored: {shown}")
    warnings = sum(1 for w in data["warnings"] if w["severity"] == "warning")
    if warnings:
        out.append(f"{warnings} warning{'' if warnings == 1 else 's'}")
    return "\n".join(out)

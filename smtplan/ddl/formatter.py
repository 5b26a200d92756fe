"""Write a :class:`~smtplan.ddl.model.Domain` back as ``.ddl`` text.

The output reads back into an equal model (positions, diagnostics and the ignored keywords take
no part in equality), which makes the formatter a canonical pretty-printer: one form per line at
the top level, an operator's parts one per line in the order head, requirements, resources,
constraints.  Comments are not kept, and ``Controllable`` / ``Observable`` forms, which have no
effect, are not written.
"""

from __future__ import annotations

from smtplan.core.norms import number_text
from smtplan.core.refs import Role
from smtplan.ddl.model import Domain, Operator, Pattern, SocialNorm

__all__ = ["ROLE_KEYWORD", "format_domain", "format_operator"]

#: The keyword each declared role is written with.
ROLE_KEYWORD: dict[Role, str] = {
    Role.SENSOR: "Sensor",
    Role.CONTEXT: "ContextVariable",
    Role.ACTUATOR: "Actuator",
}

_INDENT = "  "


def format_operator(op: Operator) -> str:
    """Return one operator as a ``(SimpleOperator ...)`` (or its own kind's) form.

    Raises
    ------
    ValueError
        If the operator has an effect but is not a ``PlanningOperator`` (no text reads back
        into such an operator).
    """
    lines = [f"({op.kind}", f"{_INDENT}(Head {op.head})"]
    for req in op.requirements:
        if req.effect and op.kind != "PlanningOperator":
            raise ValueError(f"{op.kind} {op.head} has an effect; only a PlanningOperator can")
        keyword = "AchievedState" if req.effect else "RequiredState"
        lines.append(f"{_INDENT}({keyword} {req.key} {req.ref})")
    lines.extend(f"{_INDENT}(RequiredResource {u.resource}({u.amount}))" for u in op.resources)
    lines.extend(f"{_INDENT}(Constraint {c})" for c in op.constraints)
    lines.append(")")
    return "\n".join(lines)


def _patterns(keyword: str, patterns: tuple[Pattern, ...]) -> str:
    """Return one ``(Forbidden ...)`` or ``(Obliged ...)`` line holding all the patterns."""
    return f"{_INDENT}({keyword} {' '.join(str(p) for p in patterns)})"


def _format_norm(norm: SocialNorm) -> str:
    """Return one norm as a ``(SocialNorm NAME ...)`` form, one clause per line."""
    lines = [f"(SocialNorm {norm.name}", f"{_INDENT}(Context {norm.context})"]
    if norm.scope is not None:
        lines.append(f"{_INDENT}(Scope {norm.scope})")
    if norm.forbidden:
        lines.append(_patterns("Forbidden", norm.forbidden))
    if norm.obliged:
        lines.append(_patterns("Obliged", norm.obliged))
    lines.extend(f"{_INDENT}(Constraint {c})" for c in norm.constraints)
    if norm.weight is not None:
        lines.append(f"{_INDENT}(Weight {number_text(norm.weight)})")
    lines.append(")")
    return "\n".join(lines)


def format_domain(domain: Domain) -> str:
    """Return ``domain`` as ``.ddl`` text that reads back into an equal model.

    Parameters
    ----------
    domain:
        The model, typically from :func:`~smtplan.ddl.parse_domain`.

    Returns
    -------
    str
        The text, ending with a newline.

    Raises
    ------
    ValueError
        If the model cannot be written as DDL: a variable whose role is ``UNDECLARED`` (there
        is no keyword for it) or an effect outside a ``PlanningOperator``.
    """
    blocks: list[str] = [f"(Domain {domain.name})"]

    declarations: list[str] = []
    for var in domain.variables:
        keyword = ROLE_KEYWORD.get(var.role)
        if keyword is None:
            raise ValueError(f"variable {var.name} has role {var.role.value}: no keyword for it")
        values = f" (Values {' '.join(var.values)})" if var.values is not None else ""
        declarations.append(f"({keyword} {var.name}{values})")
    if declarations:
        blocks.append("\n".join(declarations))
    if domain.resources:
        blocks.append("\n".join(f"(Resource {r.name} {r.capacity})" for r in domain.resources))
    if domain.timelines_to_show:
        blocks.append(f"(TimelinesToShow {' '.join(domain.timelines_to_show)})")

    if domain.properties:
        blocks.append(
            "\n".join(
                f"(Property {p.ref} {' '.join(f'({a} {v})' for a, v in p.attributes)})"
                for p in domain.properties
            )
        )
    if domain.costs:
        blocks.append("\n".join(f"(Cost {c.ref} {number_text(c.cost)})" for c in domain.costs))
    blocks.extend(_format_norm(n) for n in domain.norms)
    blocks.extend(format_operator(op) for op in domain.operators)
    return "\n\n".join(blocks) + "\n"

"""The scene reference, generated from the scene's pydantic models
(:mod:`lammps_susp.scene_schema`) when the docs build.

``.. scene-reference::`` writes one section per table of a scene file, with a table of its
keys (kind, required or default, what it is with its unit, what is allowed), from the same
declarations the scene reader validates with, so the manual cannot drift from the code.
"""

from docutils import nodes
from docutils.statemachine import StringList
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles


def _cell(text: str) -> str:
    """Text for a list-table cell: literal where it is code-like, escaped otherwise."""
    return text.replace("|", "\\|").replace("*", "\\*") if text else "-"


def scene_reference_lines() -> list[str]:
    """The reference as reStructuredText lines."""
    from lammps_susp import scene_schema

    lines: list[str] = []
    for table in scene_schema.reference():
        title = table.header if table.header.startswith("Inline") else f"``{table.header}``"
        lines += [title, "~" * len(title), ""]
        status = ("required" if table.required else "optional") + (
            ", an array of tables: any number of entries" if table.array else ""
        )
        lines += [f"{table.what[0].upper()}{table.what[1:]} ({status}).", ""]
        lines += [
            ".. list-table::",
            "   :header-rows: 1",
            "   :widths: 16 12 18 54",
            "",
            "   * - key",
            "     - value",
            "     - required / default",
            "     - what it is; allowed",
        ]
        for key, kind, need, what in table.rows:
            lines += [
                f"   * - ``{key}``",
                f"     - {_cell(kind)}",
                f"     - {_cell(need)}",
                f"     - {_cell(what)}",
            ]
        lines.append("")
    return lines


class SceneReference(SphinxDirective):
    has_content = False

    def run(self):
        container = nodes.container()
        nested_parse_with_titles(
            self.state,
            StringList(scene_reference_lines(), source="lammps_susp.scene_schema"),
            container,
        )
        # the generated text changes with the schema: rebuild this page when it does
        import lammps_susp.scene_schema as module

        self.env.note_dependency(module.__file__)
        return container.children


def setup(app):
    app.add_directive("scene-reference", SceneReference)
    return {"parallel_read_safe": True, "parallel_write_safe": True}

"""``.. optional-toctree::``: a toctree of the listed documents that exist.

Engineering notes (docs/structured_solver.md, docs/robustness.md) are written
alongside the code they describe and may not exist yet in a given checkout; a
plain toctree entry for a missing document is a warning, hence an error under
``sphinx-build -W``. This directive takes the same options as ``toctree`` and
keeps only the entries Sphinx found as documents.
"""

from __future__ import annotations

from typing import Any

from sphinx.directives.other import TocTree


class OptionalTocTree(TocTree):
    """A ``toctree`` whose entries that name no document are left out."""

    def run(self) -> list[Any]:
        """Filter the entries, then build the toctree as Sphinx does.

        Returns
        -------
        list of docutils nodes
        """
        env = self.state.document.settings.env
        found = env.found_docs
        _users(env).add(env.docname)
        self.content = self.content.__class__(
            [entry for entry in self.content if entry.strip() in found],
            items=[item for entry, item in zip(self.content, self.content.items) if entry.strip() in found],
        )
        return super().run() if len(self.content) else []


def _users(env: Any) -> set[str]:
    """Documents that hold an optional toctree (kept in the pickled environment)."""
    if not hasattr(env, "optional_toctree_users"):
        env.optional_toctree_users = set()
    return env.optional_toctree_users


def _outdated(app: Any, env: Any, added: set[str], changed: set[str], removed: set[str]) -> list[str]:
    # A document appearing or disappearing changes what an optional toctree lists.
    return sorted(_users(env)) if added or removed else []


def setup(app: Any) -> dict[str, Any]:
    app.add_directive("optional-toctree", OptionalTocTree)
    app.connect("env-get-outdated", _outdated)
    return {"parallel_read_safe": True, "parallel_write_safe": True}

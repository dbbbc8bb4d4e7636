"""A Griffe extension for the API page (docs/api.md, mkdocs.yml): the docstrings' Sphinx roles
(``:class:`Section```, ``:func:`~.tube```) as Markdown code spans, which mkdocstrings would
otherwise show with their role prefix. A code span, not a link: a target that the page does not
document would be a broken cross-reference, which fails ``mkdocs build --strict``."""

import re

import griffe

ROLE = re.compile(r":(?:py:)?(?:class|func|meth|mod|attr|data|exc|obj):`~?([^`]+)`")


class SphinxRoles(griffe.Extension):
    def on_instance(self, *, obj, **kwargs):
        """Rewrite the roles of each object's docstring as it is loaded."""
        if obj.docstring is not None:
            obj.docstring.value = ROLE.sub(r"`\1`", obj.docstring.value)

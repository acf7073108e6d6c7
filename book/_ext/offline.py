"""Sphinx extension: keep the built book self-contained.

Jupyter Book always loads sphinx-thebe, which declares a CDN URL for thebe on every page
(twice, which is also a JavaScript error).  The book has no live kernels, so this drops the
thebe scripts from every page.
"""


def _drop_thebe(app, pagename, templatename, context, doctree):
    scripts = context.get("script_files")
    if not scripts:
        return

    def is_thebe(js):
        name = str(js) or ""
        body = getattr(js, "attributes", {}).get("body", "") or ""
        kind = getattr(js, "attributes", {}).get("type", "") or ""
        return "thebe" in name or "THEBE_JS_URL" in body or "thebe" in kind

    context["script_files"] = [js for js in scripts if not is_thebe(js)]


def setup(app):
    app.connect("html-page-context", _drop_thebe, priority=900)
    return {"parallel_read_safe": True, "parallel_write_safe": True}

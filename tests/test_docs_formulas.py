"""No formula in code font outside code samples: the text pages and the API docstrings write
their formulas as math (``$...$`` on the MyST pages, ``:math:`` / ``.. math::`` in docstrings).

Where it looks
    Every inline code span of ``docs/**/*.md`` and ``README.md`` (found by markdown-it, as MyST
    parses them: fenced blocks, ``$...$`` math and directive bodies are not inline code), and
    every inline literal (````...````) of the docstrings the API pages render: the modules of
    each ``.. automodule::`` of ``docs/api/*.rst``, their listed members (or, with a bare
    ``:members:``, every public class and function defined in the module) and the public
    methods and properties those classes define. Doctest lines (``>>> ...``) are code samples
    and are not read.

The rule (:func:`formula_reasons`), in two steps
    1. A span that *reads as code* is never a formula: a command line (it starts with
       ``shearband``, ``python``, ``pip``, ``mpirun`` ...), an option (``--out``, ``-n 0``), a
       path (every ``/``-separated part a name of three or more characters: ``DIR/run.json``,
       ``modes/layering``), Python (a string literal, a keyword argument ``name=value``,
       ``a.b`` attribute access, an operator character alone (``^``), ``x[...]`` indexing,
       a call ``f()`` with no argument or of a snake_case name ``open_trajectory(path)``),
       a setting ``name = literal``
       (``tolerance = 1e-4``, ``initial = "random"``), or a lone name (``sigma_c``, ``chi``,
       ``tau_end``: a lone name is an identifier, whatever it spells).
    2. Of the rest, a span is a formula if it holds any of: a power ``^``; an absolute value
       or norm ``|x|``; a math function applied (``sqrt``, ``exp``, ``ln``, ``log``, ``sin``,
       ``cos``, ``max``, ``min``, ``int``, ``sum``, ``Re`` followed by ``(`` or by a term); a
       relation (``<=``, ``>=``, ``<``, ``>``, ``~``, ``<-``) or an arithmetic operator
       (``+ - * /``) between two *symbolic terms*; an ``=`` whose right side is not a
       literal; a number times a symbol (``2 r_c``, ``0.5 U``); or two or more terms of which
       one is a Greek name (``m gamma0``, ``(k, q0) = (pi, pi)``).

    A *symbolic term* is a number, a parenthesised group, or a symbol: one letter, a Greek
    name (``tau``, ``Lambda``, ``eps``), either with a ``d`` in front (``dtheta``), digits,
    primes, ``bar``, or a short subscript (``r_c``, ``u_DEM``, ``k_xi``, ``C_nn``: a letter or
    Greek name, ``_``, then up to two characters, an upper-case tag or a Greek name).

``ALLOWED`` lists the few spans the rule flags that are true code samples, each with its reason.
"""

from __future__ import annotations

import importlib
import inspect
import re
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"

_GREEK_NAMES = (
    "alpha beta gamma delta epsilon eps varepsilon zeta eta theta vartheta iota kappa lambda "
    "mu nu xi pi rho sigma varsigma tau upsilon phi varphi chi psi omega "
    "Gamma Delta Theta Lambda Xi Pi Sigma Upsilon Phi Psi Omega"
)
GREEK = _GREEK_NAMES.split()
_G = "(?:" + "|".join(sorted(GREEK, key=len, reverse=True)) + ")"

#: One symbol: a letter or Greek name (a ``d`` in front: a differential), digits, ``bar``,
#: primes, a short subscript.
SYMBOL = re.compile(
    rf"^d?(?:{_G}|[A-Za-z])(?:bar)*\d*'*"
    rf"(?:_(?:{_G}|[A-Za-z0-9]{{1,2}}|[A-Z]{{2,4}})\d*'*)?(?:bar)*$"
)
NUMBER = re.compile(r"^\d+(?:\.\d*)?(?:e[-+]?\d+)?$|^\.\d+$")

_COMMANDS = (
    "shearband",
    "python",
    "pip",
    "mpirun",
    "mpiexec",
    "lmp",
    "cd ",
    "apt-get",
    "ruff",
    "mypy",
    "sphinx",
    "pytest",
)
_NAME = r"[A-Za-z_][A-Za-z0-9_]*"
_FUNCS = r"(?:sqrt|exp|ln|log|sin|cos|tan|max|min|int|sum|Re|Im)"
_TERM = r"(?:[A-Za-z0-9_']+|\)|\()"


def _is_symbolic(token: str) -> bool:
    token = token.strip()
    if not token:
        return False
    if NUMBER.match(token) or SYMBOL.match(token):
        return True
    return token.startswith("(") or token.endswith(")")


def _is_path(span: str) -> bool:
    if " " in span or "/" not in span:
        return False
    if span.startswith(("/", "~", "$", ".")) or span.endswith("/"):
        return True
    parts = span.split("/")
    return all(
        (not p) or (len(p) >= 3 and re.fullmatch(r"[A-Za-z0-9_.<>{},*~$-]+", p) and not p.isdigit())
        for p in parts
    )


def _hard_code(s: str) -> bool:
    """A command line, an option, a path, a string literal or a keyword argument."""
    if not s or s.startswith(_COMMANDS) or re.match(r"^-{1,2}[A-Za-z]", s) or _is_path(s):
        return True
    if re.search(r"[\"]|'[^']*'", s):  # a string literal (a lone prime, n', is not one)
        return True
    if "**" in s:  # Python's power
        return True
    if re.fullmatch(r"[^\w\s]+", s):  # an operator character alone, ``^``: the character itself
        return True
    return bool(re.search(rf"{_NAME}=[^=\s]", s) and not re.search(r"[<>!]=", s))


def _soft_code(s: str) -> bool:
    """Attribute access, indexing, a call, a setting ``name = literal`` or a lone name."""
    if re.search(rf"{_NAME}\.{_NAME}", s) and not re.search(r"\d\.\d", s):
        return True
    if re.search(rf"{_NAME}\[", s) or re.search(rf"{_NAME}\(\)", s):
        return True
    if re.search(r"\b[a-z][a-z0-9]+(?:_[a-z0-9]+)*_[a-z][a-z0-9]+\(", s):  # snake_case call
        return True
    m = re.fullmatch(rf"({_NAME})\s*=\s*(\S+)", s)
    if m and (NUMBER.match(m.group(2)) or m.group(2) in ("True", "False", "None")):
        return True
    return bool(re.fullmatch(rf"~?{_NAME}", s))  # a lone name


def reads_as_code(span: str) -> bool:
    """True if ``span`` is a command, option, path, Python or a lone name (step 1)."""
    s = span.strip()
    return _hard_code(s) or _soft_code(s)


def _strong(s: str) -> list[str]:
    """The signs no code sample of these pages holds: ``^``, ``|x|``, a math function."""
    why = []
    if "^" in s:
        why.append("power ^")
    if re.search(r"(?<!\\)\|[^|\s][^|]*(?<!\\)\|", s):
        why.append("|x|")
    if re.search(rf"(?<![\w.]){_FUNCS}(?:\(|\s+[A-Za-z0-9(])", s):
        why.append("math function")
    return why


def formula_reasons(span: str) -> list[str]:
    """Why ``span`` is a formula (step 2), empty if it is not one.

    A span that reads as Python but holds a power, an absolute value or a math function
    (``GaussianKernel.aliasing_error(h) ~ 4 exp(-pi^2 w^2/h^2)``) is a formula with a name in
    it: it is flagged (write the name as code and the formula as math).
    """
    s = span.strip()
    if _hard_code(s):
        return []
    why = _strong(s)
    if _soft_code(s) and not why:
        return []
    for m in re.finditer(r"(<=|>=|<-|~|<|>|\+|\*|/|(?<![eE])-)", s):
        left = re.findall(_TERM + r"\s*$", s[: m.start()])
        right = re.findall(r"^\s*" + _TERM, s[m.end() :])
        if m.group(1) in "<>" and re.search(r"<\w+>", s):  # a placeholder, <name>
            continue
        if left and right and _is_symbolic(left[0]) and _is_symbolic(right[0]):
            why.append(f"operator {m.group(1)}")
            break
        if m.group(1) == "-" and not left and right and _is_symbolic(right[0]):
            why.append("unary minus")
            break
    m = re.search(r"(?<![<>!=])=(?!=)", s)
    if m:
        rhs = s[m.end() :].strip()
        if rhs and not NUMBER.match(rhs) and not re.fullmatch(r"[\d.,\s]+", rhs):
            why.append("= between terms")
    tail = re.search(r"(?<![\w.])\d+(?:\.\d+)?\s*([A-Za-z_][A-Za-z0-9_']*)", s)
    if tail and SYMBOL.match(tail.group(1)) and not re.match(r"[eE][-+]?\d", s[tail.start(1) :]):
        why.append("number times symbol")
    tokens = re.findall(r"[A-Za-z_][A-Za-z0-9_']*", s)
    greek = any(SYMBOL.match(t) and re.search(_G, t) for t in tokens)
    if (
        len(tokens) >= 2
        and greek
        and all(SYMBOL.match(t) or re.fullmatch(_FUNCS, t) for t in tokens)
    ):
        why.append("Greek symbols")
    return why


#: Flagged spans that are true code samples: ``(where, span) -> reason``; ``where`` is a
#: page (``docs/tdgl.md``) or a dotted docstring owner.
ALLOWED: dict[tuple[str, str], str] = {
    ("docs/tdgl.md", "exp log sqrt sin cos tan sinh cosh tanh asin acos atan abs erf min max"): (
        "the function names an expression string may call, as the user types them"
    ),
}


# ------------------------------------------------------------------------- the collectors
def _markdown_files() -> list[Path]:
    files = sorted(DOCS.rglob("*.md")) + [ROOT / "README.md"]
    return [p for p in files if "_build" not in p.parts and "gallery" not in p.parts]


def markdown_spans(text: str) -> list[str]:
    """The inline code spans of a MyST page, as MyST's parser (markdown-it) sees them."""
    from markdown_it import MarkdownIt
    from mdit_py_plugins.dollarmath import dollarmath_plugin

    md = MarkdownIt("commonmark").enable("table").use(dollarmath_plugin, double_inline=True)
    out = []

    def walk(tokens):
        for tok in tokens:
            if tok.type == "code_inline":
                out.append(tok.content)
            if tok.children:
                walk(tok.children)

    walk(md.parse(text))
    return out


_LITERAL = re.compile(r"(?<![`\w])``(?!`)(.+?)(?<!`)``(?![`\w])", re.S)


def rst_spans(doc: str) -> list[str]:
    """The inline literals (````...````) of a docstring, outside doctest lines."""
    text = "\n".join(
        line for line in doc.splitlines() if not line.lstrip().startswith((">>>", "..."))
    )
    return [m.group(1).replace("\n", " ") for m in _LITERAL.finditer(text)]


def _api_modules() -> Iterator[tuple[str, list[str] | None]]:
    """``(module, members or None for all)`` of every ``.. automodule::`` of the API pages."""
    for page in sorted((DOCS / "api").glob("*.rst")):
        lines = page.read_text().splitlines()
        for k, line in enumerate(lines):
            m = re.match(r"\.\. automodule::\s+(\S+)", line)
            if not m:
                continue
            members: list[str] | None = []
            body = []
            for nxt in lines[k + 1 :]:
                if nxt.strip() and not nxt.startswith(" "):
                    break
                body.append(nxt)
            opt = "\n".join(body)
            mm = re.search(r":members:(.*?)(?=\n\s*:|\Z)", opt, re.S)
            if mm is None:
                members = []
            elif mm.group(1).strip():
                members = [n.strip() for n in re.split(r"[,\s]+", mm.group(1)) if n.strip()]
            else:
                members = None
            yield m.group(1), members


def _owned(module, members: list[str] | None) -> Iterator[tuple[str, object]]:
    if members is None:
        names = getattr(module, "__all__", None) or [
            n
            for n, o in vars(module).items()
            if not n.startswith("_")
            and (inspect.isclass(o) or inspect.isfunction(o) or hasattr(o, "py_func"))
            and getattr(o, "__module__", None) == module.__name__
        ]
    else:
        names = members
    for name in names:
        obj = getattr(module, name, None)
        if obj is None:
            continue
        yield f"{module.__name__}.{name}", obj
        if inspect.isclass(obj):
            for attr, member in vars(obj).items():
                if attr.startswith("_") and attr != "__init__":
                    continue
                if isinstance(member, (staticmethod, classmethod)):
                    member = member.__func__
                if isinstance(member, property):
                    member = member.fget
                if inspect.isfunction(member):
                    yield f"{module.__name__}.{name}.{attr}", member


def docstrings() -> Iterator[tuple[str, str]]:
    """``(owner, docstring)`` of every module, class, function and method the API renders."""
    seen = set()
    for module_name, members in _api_modules():
        try:
            module = importlib.import_module(module_name)
        except ImportError:  # pragma: no cover - an optional extra is missing
            continue
        items = [(module_name, module)] + list(_owned(module, members))
        for owner, obj in items:
            doc = obj.__doc__ if not isinstance(obj, (int, float, str, tuple, dict)) else None
            if doc and owner not in seen:
                seen.add(owner)
                yield owner, inspect.cleandoc(doc)


def flagged_on_pages() -> list[tuple[str, str, list[str]]]:
    out = []
    for page in _markdown_files():
        where = str(page.relative_to(ROOT))
        for span in markdown_spans(page.read_text()):
            why = formula_reasons(span)
            if why and (where, span) not in ALLOWED:
                out.append((where, span, why))
    return out


def flagged_in_docstrings() -> list[tuple[str, str, list[str]]]:
    out = []
    for owner, doc in docstrings():
        for span in rst_spans(doc):
            why = formula_reasons(span)
            if why and (owner, span) not in ALLOWED:
                out.append((owner, span, why))
    return out


# ------------------------------------------------------------------------------- the tests
FORMULAS = [
    "|x|, |y| <= r_c = 4 w",
    "GaussianKernel.aliasing_error(h) ~ 4 exp(-pi^2 w^2/h^2)",
    "V_i = v_i - u_DEM(z_i)",
    "0 < dt <= t_c/10",
    "D1 = D tau^2/eps^2",
    "eps = 2d/L",
    "(xi, zeta) = eps (x, y)",
    "2 r_c",
    "r_c / 2",
    "m gamma0",
    "C_nn(s)/C_nn(0)",
    "||A_s(t2)||",
    "exp(int sigma ds)",
    "dt = t_c/400",
    "Dzeta = D",
    "<|V|^2> = 0.01582",
]
NOT_FORMULAS = [
    "shearband coeffs --area-fraction 0.18",
    "--out DIR",
    "-n 0",
    "DIR/stages/<name>-<hash>/",
    "modes/layering",
    "tdgl_<source>",
    'kelvin="quadratic"',
    'initial = "random"',
    "tolerance = 1e-4",
    "PARALLEL_MIN_PARTICLES = 8192",
    "np.roll",
    'info["backend"]',
    "open_trajectory(path)",
    "solve()",
    "sigma_c",
    "chi",
    "~shearband.tdgl.pdes.HybridTDGL3",
    "x, y, vx, vy",
    "3e-9",
    'pip install -e ".[mpi]"',
    "shearband tdgl --order 3\\|5",
    "^",
]


@pytest.mark.parametrize("span", FORMULAS)
def test_the_detector_flags_a_formula(span):
    assert formula_reasons(span), span


@pytest.mark.parametrize("span", NOT_FORMULAS)
def test_the_detector_leaves_code_alone(span):
    assert not formula_reasons(span), (span, formula_reasons(span))


def test_the_collectors_find_a_planted_formula_span_and_skip_code_and_math():
    page = (
        "Text with `eps = 2d/L` and $\\epsilon = 2d/L$.\n\n"
        "```python\nx = a^2\n```\n\n| a | `tau^2` |\n|---|---|\n| 1 | 2 |\n"
    )
    spans = markdown_spans(page)
    assert spans == ["eps = 2d/L", "tau^2"]
    assert all(formula_reasons(s) for s in spans)
    doc = "Do it.\n\nThe rate ``sigma_c + D q^2`` of ``run``.\n\n>>> f(``x^2``)\n"
    assert rst_spans(doc) == ["sigma_c + D q^2", "run"]
    assert [bool(formula_reasons(s)) for s in rst_spans(doc)] == [True, False]


def test_the_docstring_collector_reads_the_api_pages():
    owners = {owner for owner, _ in docstrings()}
    assert "shearband.tdgl.pdes.HybridTDGL3" in owners
    assert "shearband.coarse.grainer" in owners
    assert len(owners) > 200


def test_every_allow_listed_span_is_still_there_and_still_flagged():
    pages = {str(p.relative_to(ROOT)): markdown_spans(p.read_text()) for p in _markdown_files()}
    docs = {o: rst_spans(d) for o, d in docstrings()}
    for (where, span), reason in ALLOWED.items():
        assert reason
        found = pages.get(where, docs.get(where, []))
        assert span in found, (where, span)
        assert formula_reasons(span), (where, span)


def test_no_formula_in_code_font_on_the_text_pages():
    bad = flagged_on_pages()
    assert not bad, f"{len(bad)} formulas in code font (write them as $...$):\n" + "\n".join(
        f"  {w}: `{s}` ({', '.join(r)})" for w, s, r in bad
    )


def test_no_formula_in_code_font_in_the_api_docstrings():
    bad = flagged_in_docstrings()
    assert not bad, f"{len(bad)} formulas in code font (write them as :math:`...`):\n" + "\n".join(
        f"  {w}: ``{s}`` ({', '.join(r)})" for w, s, r in bad
    )


if __name__ == "__main__":  # pragma: no cover - by hand: the counts per page
    from collections import Counter

    print(Counter(w for w, _, _ in flagged_on_pages()))
    print("docstrings:", len(flagged_in_docstrings()))

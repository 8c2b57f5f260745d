r"""The paper's tables from :func:`lgts.experiments.aggregate.summarise`: Markdown, CSV, LaTeX.

Per setting: approach, interactions (mean ± SD), success (mean ± SD), spec success
(mean ± SD, where the runs report it), goal reached (runs), trials and the wall-clock of
a run (the least to the most; Markdown and CSV), then the graph
edit distance between the LLM graphs and the oracle graph, and Welch's t-test of each
approach's interactions against LgTS's (a sentence under the table, a CSV column, the
LaTeX caption). Markdown renders on a code host (GitHub tables); LaTeX uses booktabs
(``\usepackage{booktabs}``).
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence

from lgts.experiments.aggregate import REFERENCE, SettingSummary, Stat

FORMATS = ("md", "csv", "latex")
HEADER = ("approach", "interactions", "success", "spec success", "goal reached", "trials",
          "wall-clock per run")


def render(summaries: Sequence[SettingSummary], fmt: str, *,
           figures: Mapping[str, Sequence[str]] | None = None, title: str = "") -> str:
    """The tables in format ``fmt`` (``md``, ``csv`` or ``latex``).

    Args:
        summaries: the settings' tables.
        fmt: the format.
        figures: setting name (or ``""`` for the whole report) -> figure files to link
            (Markdown only).
        title: a heading (Markdown) or comment (LaTeX).

    Raises:
        UnknownNameError: an unknown format.
    """
    if fmt == "md":
        return markdown(summaries, figures=figures, title=title)
    if fmt == "csv":
        return to_csv(summaries)
    if fmt == "latex":
        return latex(summaries, title=title)
    from lgts.errors import UnknownNameError

    raise UnknownNameError("format", fmt, FORMATS)


def markdown(summaries: Sequence[SettingSummary], *,
             figures: Mapping[str, Sequence[str]] | None = None, title: str = "") -> str:
    """Markdown: a heading, a table and the edit distance per setting."""
    figures = figures or {}
    lines = [f"# {title}", ""] if title else []
    for summary in summaries:
        setting = summary.setting
        lines.append(f"## {setting.name}")
        lines.append("")
        lines.append(_describe(summary))
        lines.append("")
        lines.append("| " + " | ".join(HEADER) + " |")
        lines.append("| --- | ---: | ---: | ---: | ---: | ---: | ---: |")
        for row in summary.rows:
            lines.append("| " + " | ".join([
                row.approach, _md(row.interactions, 0), _md(row.success, 2),
                _md(row.spec_success, 2), f"{row.reached}/{row.trials}", str(row.trials),
                _clock_range(row.wall_range),
            ]) + " |")
        lines.append("")
        tests = _tests(summary)
        if tests:
            lines.append(tests)
            lines.append("")
        if summary.ged is not None:
            lines.append(f"Graph edit distance, LLM graphs to the oracle graph: "
                         f"{_md(summary.ged.stat, 2)} over {summary.ged.stat.n} graph(s)"
                         f"{'' if summary.ged.exact else ' (not all proven optimal)'}.")
            lines.append("")
        if setting.unfinished:
            lines.append(unfinished_note(setting.unfinished))
            lines.append("")
        for path in figures.get(setting.name, ()):
            lines.append(f"![{setting.name}]({path})")
            lines.append("")
    for path in figures.get("", ()):
        lines.append(f"![sweep]({path})")
        lines.append("")
    return "\n".join(lines).rstrip() + "\n"


def to_csv(summaries: Sequence[SettingSummary]) -> str:
    """CSV: one row per setting and approach, means and SDs as numbers."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["setting", "env", "axis", "approach", "trials", "reached",
                     "interactions_mean", "interactions_sd", "success_mean", "success_sd",
                     "spec_success_mean", "spec_success_sd", "spec_success_n",
                     "ged_mean", "ged_sd", "ged_graphs", "wall_s_mean",
                     f"p_interactions_vs_{REFERENCE}", "wall_s_min", "wall_s_max",
                     "unfinished"])
    for summary in summaries:
        s = summary.setting
        ged = summary.ged
        for row in summary.rows:
            writer.writerow([
                s.name, s.env, _num(s.axis), row.approach, row.trials, row.reached,
                _num(row.interactions.mean), _num(row.interactions.sd),
                _num(row.success.mean), _num(row.success.sd),
                _num(row.spec_success.mean), _num(row.spec_success.sd), row.spec_success.n,
                _num(None if ged is None else ged.stat.mean),
                _num(None if ged is None else ged.stat.sd), 0 if ged is None else ged.stat.n,
                _num(row.wall_s.mean), _num(row.p_interactions),
                *((_num(v) for v in row.wall_range) if row.wall_range else ("", "")),
                len(s.unfinished),
            ])
        if not summary.rows and s.unfinished:  # a setting of which nothing has finished
            writer.writerow([s.name, s.env, _num(s.axis), "", 0, 0, *[""] * 14,
                             len(s.unfinished)])
    return buffer.getvalue()


def latex(summaries: Sequence[SettingSummary], *, title: str = "") -> str:
    r"""LaTeX: one booktabs ``table`` per setting (needs ``\usepackage{booktabs}``)."""
    lines = [f"% {title}"] if title else []
    lines.append("% generated by lgts report; needs \\usepackage{booktabs}")
    for summary in summaries:
        s = summary.setting
        caption = tex_escape(_describe(summary))
        if summary.ged is not None:
            caption += (f" Graph edit distance of the LLM graphs to the oracle graph: "
                        f"{_tex(summary.ged.stat, 2)}.")
        tests = _tests(summary)
        if tests:
            caption += " " + tex_escape(tests)
        if s.unfinished:
            caption += " " + tex_escape(unfinished_note(s.unfinished))
        lines += [
            "\\begin{table}[t]",
            "\\centering",
            f"\\caption{{{tex_escape(s.name)}: {caption}}}",
            "\\begin{tabular}{lrrrr}",
            "\\toprule",
            "Approach & Interactions & Success & Spec success & Trials \\\\",
            "\\midrule",
        ]
        for row in summary.rows:
            lines.append(f"{tex_escape(row.approach)} & {_tex_sci(row.interactions)} & "
                         f"{_tex(row.success, 2)} & {_tex(row.spec_success, 2)} & "
                         f"{row.trials} \\\\")
        lines += ["\\bottomrule", "\\end{tabular}", "\\end{table}", ""]
    return "\n".join(lines)


def unfinished_note(directories: Sequence[str]) -> str:
    """``Not finished: 2 job(s) (a, b).``: the run directories without a result (five named).

    Examples:
        >>> unfinished_note(["lgts-seed3", "lgts-seed4"])
        'Not finished: 2 job(s) (lgts-seed3, lgts-seed4).'
    """
    more = ", ..." if len(directories) > 5 else ""
    return (f"Not finished: {len(directories)} job(s) ({', '.join(directories[:5])}{more}).")


def _tests(summary: SettingSummary) -> str:
    """The sentence of Welch's t-tests against the reference approach ("" when none)."""
    parts = [f"{row.approach} {_p(row.p_interactions)}" for row in summary.rows
             if row.p_interactions is not None]
    if not parts:
        return ""
    return (f"Welch's t-test of the interactions against {REFERENCE} (two-sided p): "
            + ", ".join(parts) + ".")


def _p(p: float) -> str:
    """A p-value to two significant places, ``< 0.001`` below that.

    Examples:
        >>> [_p(v) for v in (0.2605, 0.0123, 0.0004)]
        ['0.26', '0.012', '< 0.001']
    """
    if p < 0.001:
        return "< 0.001"
    return f"{p:.2g}" if p < 0.1 else f"{p:.2f}"


def _clock(seconds: float) -> str:
    """Seconds on the clock, as ``43s``, ``7m48s`` or ``1h19m45s`` (rounded to the second).

    Examples:
        >>> [_clock(v) for v in (42.6, 468.2, 2614.0, 4785.4)]
        ['43s', '7m48s', '43m34s', '1h19m45s']
    """
    total = int(round(seconds))
    hours, rest = divmod(total, 3600)
    minutes, secs = divmod(rest, 60)
    if hours:
        return f"{hours}h{minutes:02d}m{secs:02d}s"
    return f"{minutes}m{secs:02d}s" if minutes else f"{secs}s"


def _clock_range(span: tuple[float, float] | None) -> str:
    """The least to the most wall-clock of a row's runs (one figure when they agree).

    Examples:
        >>> _clock_range((468.2, 2614.0)), _clock_range((60.0, 60.4)), _clock_range(None)
        ('7m48s–43m34s', '1m00s', '–')
    """
    if span is None:
        return "–"
    low, high = _clock(span[0]), _clock(span[1])
    return low if low == high else f"{low}–{high}"


def _describe(summary: SettingSummary) -> str:
    s = summary.setting
    kwargs = ", ".join(f"{k}={v}" for k, v in s.env_kwargs.items())
    env = f"{s.env} ({kwargs})" if kwargs else s.env
    trials = sum(r.trials for r in summary.rows)
    text = f"{env}: {trials} finished run(s)." if env else f"{trials} finished run(s)."
    return text + " Interactions and success: mean ± SD over the trials."


def _md(stat: Stat, digits: int) -> str:
    if stat.mean is None:
        return "–"
    if digits == 0:
        text = f"{stat.mean:,.0f}"
        return text if stat.sd is None else f"{text} ± {stat.sd:,.0f}"
    text = f"{stat.mean:.{digits}f}"
    return text if stat.sd is None else f"{text} ± {stat.sd:.{digits}f}"


def _tex(stat: Stat, digits: int) -> str:
    if stat.mean is None:
        return "--"
    text = f"{stat.mean:.{digits}f}"
    return f"${text}$" if stat.sd is None else f"${text} \\pm {stat.sd:.{digits}f}$"


def _tex_sci(stat: Stat) -> str:
    r"""``$(2.73 \pm 0.31) \times 10^{5}$``: mean and SD over one power of ten."""
    if stat.mean is None:
        return "--"
    if stat.mean == 0:
        return "$0$"
    power = int(math.floor(math.log10(abs(stat.mean))))
    scale = 10.0 ** power
    if stat.sd is None:
        return f"${stat.mean / scale:.2f} \\times 10^{{{power}}}$"
    return f"$({stat.mean / scale:.2f} \\pm {stat.sd / scale:.2f}) \\times 10^{{{power}}}$"


def tex_escape(text: str) -> str:
    r"""Escape LaTeX's special characters.

    Examples:
        >>> tex_escape("a_b & {c} ± 1")
        'a\\_b \\& \\{c\\} $\\pm$ 1'
        >>> tex_escape("p < 0.001")
        'p $<$ 0.001'
    """
    table = {"\\": "\\textbackslash{}", "&": "\\&", "%": "\\%", "_": "\\_", "#": "\\#",
             "$": "\\$", "{": "\\{", "}": "\\}", "~": "\\textasciitilde{}",
             "^": "\\textasciicircum{}", "±": "$\\pm$", "<": "$<$", ">": "$>$"}
    return "".join(table.get(c, c) for c in text)


def _num(value: float | int | None) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, float) and value.is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(value) if isinstance(value, float) else str(value)

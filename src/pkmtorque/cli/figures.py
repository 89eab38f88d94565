"""The figures of ``reproduce`` and ``report``: rendered in memory, written into ``--outdir``
all together or not at all (:class:`pkmtorque.fileio.OutputFiles`)."""

from __future__ import annotations

from pathlib import Path

from ..errors import InputError, SingularityError
from ..fileio import OutputFiles
from .common import fmt_values

__all__ = [
    "FIGURES",
    "DEFAULT_OUTDIR",
    "check_outdir",
    "make_outdir",
    "figure_paths",
    "guard_figures",
    "render_figures",
    "write_rendered",
    "write_all_rendered",
    "write_figures",
]

#: the figures ``reproduce`` and ``report`` write, per case: name pattern -> what it is
FIGURES = {
    "fig4": "{name}_fig4.png: Fig. 4 style, tau_i(c) lines and the optimal vertex at the "
    "sample where the min-max peak occurs (r = 1 only)",
    "fig5": "{name}_fig5.png: Fig. 5 style, every actuator's effort along the path",
    "peaks": "{name}_peaks.png: peak effort per method (beside the paper's, for reproduce)",
    "duty": "{name}_duty.png: duty figures per actuator and method and the loop forces along "
    "the path (timed paths only: --period, or a CSV time column)",
}
DEFAULT_OUTDIR = "pkmtorque-figures"


def check_outdir(text: str) -> Path:
    """Check --outdir before the work; it is created only when the figures are written."""
    if str(text).strip() == "":
        raise InputError("empty folder name (give a folder, e.g. --outdir figures)", key="--outdir")
    d = Path(text)
    from ..fileio import check_name_length

    for part in (d, *d.parents):
        check_name_length(part, "--outdir")
    try:
        exists = d.exists()
    except OSError as exc:
        raise InputError(f"{exc.strerror or exc}", key="--outdir", location=str(text)) from None
    if exists and not d.is_dir():
        raise InputError("exists and is not a folder", key="--outdir", location=str(text))
    anc = d.absolute()
    while not anc.exists() and anc != anc.parent:
        anc = anc.parent
    if not anc.is_dir():
        raise InputError(
            f"cannot create it: '{anc}' is not a folder", key="--outdir", location=str(text)
        )
    return d


def make_outdir(d: Path) -> None:
    try:
        d.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(
            f"cannot create it: {exc.strerror or exc}", key="--outdir", location=str(d)
        ) from None


def figure_paths(outdir: Path, name: str) -> dict[str, Path]:
    """Figure kind -> the file :func:`write_figures` may write for this name."""
    return {kind: outdir / f"{name}_{kind}.png" for kind in FIGURES}


def guard_figures(inputs: list, outdir: Path, names: list[str]) -> None:
    """Check the figure files before the work (the folder may not exist yet: then none of
    them can be an input or a special file)."""
    if not outdir.is_dir():
        return
    with OutputFiles(inputs=inputs) as out:
        for name in names:
            for f in figure_paths(outdir, name).values():
                out.claim(f, "--outdir")


def render_figures(
    st,
    name: str,
    title: str,
    scale: float,
    unit: str,
    paper=None,
    rates=None,
    paper_rates=None,
) -> tuple[dict[str, tuple[str, bytes]], list[str]]:
    """Render a study's figures (:data:`FIGURES`) in memory, PNG.

    Returns:
        Figure kind -> (file name, PNG bytes), and notes on the figures skipped.
    """
    from .. import plots
    from ..studies import c_profile

    figs: dict[str, tuple[str, bytes]] = {}
    notes: list[str] = []
    best = st.best()
    k = st.peak_sample[best]
    if st.redundancy == 1:
        try:
            prof = c_profile(st.j[k], st.wrench_at(k))
        except SingularityError as exc:
            notes.append(f"{name}_fig4.png skipped: {exc}")
        else:
            pose = fmt_values(st.task, st.poses[k], digits=4)
            fig = plots.figure_c_profile(
                prof,
                actuated=st.actuated,
                scale=scale,
                unit=unit,
                title=f"{title}: null-space coefficient at sample {k} "
                f"({pose}), where the {best} peak occurs",
            )
            figs["fig4"] = (f"{name}_fig4.png", plots.render_figure(fig))
    else:
        notes.append(
            f"{name}_fig4.png skipped: redundancy r = {st.redundancy}; only r = 1 has "
            "a scalar null-space coefficient c"
        )
    fig = plots.figure_profiles(
        st, scale=scale, unit=unit, title=f"{title}: actuator efforts along the path"
    )
    figs["fig5"] = (f"{name}_fig5.png", plots.render_figure(fig))
    fig = plots.figure_peaks(
        st.max_abs,
        paper,
        scale=scale,
        unit=unit,
        rates=rates,
        paper_rates=paper_rates,
        title=f"{title}: peak effort over the path",
    )
    figs["peaks"] = (f"{name}_peaks.png", plots.render_figure(fig))
    return figs, notes


def write_rendered(
    outdir: Path, figs: dict[str, tuple[str, bytes]], inputs: list | None = None
) -> dict[str, str]:
    """Every figure into ``outdir``, all or none (a folder created here is removed again
    when the figures cannot be written)."""
    written = write_all_rendered(outdir, [figs], inputs or [])
    return written[0]


def write_all_rendered(
    outdir: Path, rendered: list[dict[str, tuple[str, bytes]]], inputs: list
) -> list[dict[str, str]]:
    created = not outdir.exists()
    make_outdir(outdir)
    try:
        with OutputFiles(inputs=inputs) as out:
            for figs in rendered:
                for _, (f, _) in figs.items():
                    out.claim(outdir / f, "--outdir")
            for figs in rendered:
                for _, (f, data) in figs.items():
                    out.stage(outdir / f, data)
            out.commit()
    except BaseException:
        if created:
            try:
                outdir.rmdir()
            except OSError:
                pass
        raise
    return [{kind: str(outdir / f) for kind, (f, _) in figs.items()} for figs in rendered]


def write_figures(
    st,
    outdir: Path,
    name: str,
    title: str,
    scale: float,
    unit: str,
    paper=None,
    rates=None,
    paper_rates=None,
) -> tuple[dict[str, str], list[str]]:
    """Write a study's figures (:data:`FIGURES`) into ``outdir``, and no other file.

    Every figure is rendered in memory first; ``outdir`` is created (if missing) only then,
    and the figures are written all together or not at all.

    Args:
        st: the :class:`pkmtorque.studies.PathStudy`.
        outdir: the folder (created if missing).
        name: the file name prefix (``2rrr`` -> ``2rrr_fig4.png`` ...).
        title: the figures' title prefix.
        scale, unit: display unit of the efforts (1000, ``"N·mm"``).
        paper, rates, paper_rates: the paper's peaks [unit] and the rates [%], for the bars.

    Returns:
        Figure kind -> path written, and notes on the figures skipped (Fig. 4 for r != 1).
    """
    figs, notes = render_figures(st, name, title, scale, unit, paper, rates, paper_rates)
    return write_rendered(Path(outdir), figs), notes

"""The explorer page (Panel on Bokeh): widgets and figures wired to a :class:`Session`.

All computing lives in :mod:`wetgranular.explore.session`; this module builds the widgets
and figures, forwards user actions to the session and redraws what changed.  Redrawing
happens in the page's own event loop (the background sweeps never touch Bokeh models): every
change of the session schedules one redraw on the page's next tick (several changes before
it runs give one redraw), and a slow periodic callback comparing :attr:`Session.version`
is kept as a safety net, so a running refinement never blocks the page and a published
diagram is sent at once rather than at the next poll.

Nothing the page sends is evaluated: field texts go to the same parsers as the CLI options,
an uploaded states CSV to the observations parser; the only files read are the dataset given
on the command line, and the only files offered are the downloads.

Examples
--------
>>> import numpy as np, wetgranular as wg
>>> from wetgranular.explore.app import Explorer
>>> from wetgranular.explore.session import Session
>>> s = Session(wg.preset("A", rupture="instant"), np.linspace(40, 60, 3), np.linspace(5, 15, 5))
>>> s.recompute(wait=True)
>>> page = Explorer(s)  # draws the published diagram
>>> page.tap(50.0, 10.0)  # what a click on the cell (50 Hz, 10) does
>>> page.traj_fig.title.text
'f = 50 Hz, Γ = 10: sticking, period 3, class I'
>>> page.sources["image"].data["state"][0].shape
(5, 3)
"""

from __future__ import annotations

import html
import logging
import threading
from typing import Any

from .fields import field_specs
from .figures import (
    diagram_data,
    legend_html,
    make_diagram_figure,
    make_strip_figure,
    make_trajectory_figure,
    overlay_data,
    point_html,
    strip_data,
    trajectory_data,
)
from .session import Session, as_stream

log = logging.getLogger(__name__)

__all__ = ["Explorer", "POLL_MS"]

#: Period of the safety-net redraw callback (ms); redraws are pushed by the session.
POLL_MS = 500


def _msg_html(text: str | None) -> str:
    if not text:
        return ""
    return f'<div style="color:#b00020;font-size:12px">{html.escape(text)}</div>'


class Explorer:
    """The explorer page of one session (``.layout`` is the servable Panel object).

    Parameters
    ----------
    session : Session
        State and computations of this page.
    title : str, optional
        Heading of the page.
    """

    def __init__(self, session: Session, *, title: str | None = None) -> None:
        import panel as pn
        from bokeh.events import Tap

        from ..plotting.diagram import diagram_colours

        self.session = session
        self._seen = -1
        self._shown_id: int | None = None
        self._point_id: int | None = None
        self._onsets_id: int | None = None
        self._callback = None
        self._doc = None  # the Bokeh document of the served page (set when it loads)
        self._tick_pending = False
        self._tick_lock = threading.Lock()
        s = session
        blank = _blank_dataset(s)
        ds0 = s.shown.ds if s.shown is not None else blank
        p0 = s.shown.params if s.shown is not None else s.params
        self.fig, self.sources = make_diagram_figure(diagram_data(ds0), overlay_data(ds0, p0))
        self.fig.on_event(Tap, self._on_tap)
        self.traj_fig, self.traj_sources = make_trajectory_figure()
        self.strip_fig, self.strip_sources = make_strip_figure()
        self.legend = pn.pane.HTML(
            legend_html(diagram_colours(ds0)[1]), width=170, css_classes=["wg-legend-pane"]
        )
        self.status = pn.pane.HTML("", css_classes=["wg-status"], width=760)
        self.progress = pn.indicators.Progress(value=0, max=100, width=300, bar_color="info")
        self.point = pn.pane.HTML(point_html(None), width=260, css_classes=["wg-point-pane"])

        # parameter fields
        self.inputs: dict[str, Any] = {}
        self.messages: dict[str, Any] = {}
        primary, other = [], []
        for spec in field_specs():
            if spec.kind == "choice":
                w = pn.widgets.Select(
                    label=spec.label,
                    options=list(spec.choices),
                    value=s.texts[spec.name],
                    css_classes=[f"wg-field-{spec.name}"],
                    width=260,
                )
            else:
                w = pn.widgets.TextInput(
                    label=spec.label,
                    value=s.texts[spec.name],
                    placeholder="derived" if spec.optional else "",
                    css_classes=[f"wg-field-{spec.name}"],
                    width=260,
                )
            w.param.watch(lambda ev, name=spec.name: self._on_field(name, ev.new), "value")
            msg = pn.pane.HTML("", css_classes=[f"wg-msg-{spec.name}"], width=260, margin=(0, 10))
            self.inputs[spec.name] = w
            self.messages[spec.name] = msg
            (primary if spec.primary else other).append(pn.Column(w, msg, margin=0))

        # grid
        self.f_input = pn.widgets.TextInput(
            label="f: start:stop:step [Hz]", value=_range_text(s.f), width=125,
            css_classes=["wg-field-f"],
        )  # fmt: skip
        self.g_input = pn.widgets.TextInput(
            label="Γ: start:stop:step", value=_range_text(s.gamma), width=125,
            css_classes=["wg-field-gamma"],
        )  # fmt: skip
        for w in (self.f_input, self.g_input):
            w.param.watch(lambda ev: self._on_grid(), "value")
        self.messages["grid"] = pn.pane.HTML("", css_classes=["wg-msg-grid"], width=260)

        # observations and exports
        self.upload = pn.widgets.FileInput(accept=".csv", width=260, css_classes=["wg-upload"])
        self.upload.param.watch(self._on_upload, "value")
        self.messages["observations"] = pn.pane.HTML("", css_classes=["wg-msg-obs"], width=260)
        self.messages["export"] = pn.pane.HTML("", css_classes=["wg-msg-export"], width=260)
        self.downloads = {
            "netcdf": self._download("diagram.nc", "diagram NetCDF", s.export_netcdf),
            "png": self._download("diagram.png", "figure PNG", lambda: s.export_figure("png")),
            "pdf": self._download("diagram.pdf", "figure PDF", lambda: s.export_figure("pdf")),
            "preset": self._download("preset.toml", "preset TOML", s.export_preset),
            "point": self._download("point.json", "point JSON", s.export_point),
        }
        self.downloads["point"].disabled = True

        heading = title or "wetgranular explorer"
        sidebar = pn.Column(
            pn.pane.HTML(f"<h3 style='margin:4px 0'>{html.escape(heading)}</h3>"),
            pn.Row(self.f_input, self.g_input, margin=0),
            self.messages["grid"],
            pn.Card(*primary, title="parameters", width=290, margin=(5, 0)),
            pn.Card(*other, title="more parameters", collapsed=True, width=290, margin=(5, 0)),
            pn.Card(
                pn.pane.HTML(
                    "<div style='font-size:12px'>states CSV (the <code>stability</code> "
                    "command's schema): observed onsets are drawn on the diagram</div>"
                ),
                self.upload,
                self.messages["observations"],
                title="observations",
                width=290,
                margin=(5, 0),
            ),
            pn.Card(
                *self.downloads.values(),
                self.messages["export"],
                title="export",
                width=290,
                margin=(5, 0),
            ),
            width=300,
        )
        self.diagram_pane = pn.pane.Bokeh(self.fig)
        self.traj_pane = pn.pane.Bokeh(self.traj_fig)
        self.strip_pane = pn.pane.Bokeh(self.strip_fig)
        main = pn.Column(
            pn.Row(self.status, self.progress),
            pn.Row(self.diagram_pane, self.legend),
            pn.Row(self.point, self.traj_pane, self.strip_pane),
        )
        self.layout = pn.Row(sidebar, main, css_classes=["wg-explorer"])
        self.poll()
        pn.state.onload(self._start_polling)

    # ------------------------------------------------------------------ Panel protocol
    def __panel__(self):
        """The servable layout (lets ``pn.panel(explorer)`` and notebooks show it)."""
        return self.layout

    def servable(self, *args: Any, **kwargs: Any):
        """Mark the layout servable (``panel serve``)."""
        return self.layout.servable(*args, **kwargs)

    def _start_polling(self) -> None:
        import panel as pn

        if self._callback is None:
            self._callback = pn.state.add_periodic_callback(self.poll, period=POLL_MS)
        doc = pn.state.curdoc
        if doc is not None and doc.session_context is not None:
            pn.state.on_session_destroyed(self._closed)
            self._doc = doc
            self.session.on_change(self._push)

    def _push(self) -> None:
        """Schedule one redraw on the page's event loop (called from any thread).

        ``Document.add_next_tick_callback`` is the one Bokeh call that is safe from another
        thread; changes arriving before the redraw runs are drawn by that one redraw.
        """
        doc = self._doc
        if doc is None:
            return
        with self._tick_lock:
            if self._tick_pending:
                return
            self._tick_pending = True
        try:
            doc.add_next_tick_callback(self._tick)
        except Exception:  # noqa: BLE001 - the document went away: the poll stops too
            with self._tick_lock:
                self._tick_pending = False
            log.debug("redraw not scheduled", exc_info=True)

    def _tick(self) -> None:
        from panel.io.state import set_curdoc

        with self._tick_lock:
            self._tick_pending = False
        with set_curdoc(self._doc):
            self.poll()

    def _closed(self, session_context) -> None:  # Bokeh checks this exact signature
        """The tab went away: stop redrawing and stop its computations."""
        if self._callback is not None:
            self._callback.stop()
        self._doc = None
        self.session.close()

    # ------------------------------------------------------------------ user actions
    def _on_field(self, name: str, text: str) -> None:
        self.session.set_field(name, text)
        self.poll()

    def _on_grid(self) -> None:
        self.session.set_grid(self.f_input.value, self.g_input.value)
        self.poll()

    def _on_tap(self, event: Any) -> None:
        self.tap(event.x, event.y)

    def tap(self, f: float, gamma: float) -> None:
        """What a click at (f, Gamma) on the diagram does."""
        from ..base.errors import InputError

        try:
            self.session.click(f, gamma)
        except InputError as exc:
            self.messages["export"].object = _msg_html(f"error: {exc}")
        self.poll()

    def _on_upload(self, event: Any) -> None:
        if event.new is None:
            return
        self.session.load_states(event.new, self.upload.filename or "states.csv")
        self.poll()

    def _download(self, filename: str, label: str, make):
        import panel as pn

        def callback():
            from ..base.errors import InputError

            try:
                data = make()
            except InputError as exc:
                self.messages["export"].object = _msg_html(f"error: {exc}")
                return as_stream(b"")
            self.messages["export"].object = ""
            return as_stream(data)

        return pn.widgets.FileDownload(
            callback=callback,
            filename=filename,
            label=label,
            embed=False,
            width=260,
            css_classes=[f"wg-download-{filename.replace('.', '-')}"],
        )

    # ------------------------------------------------------------------ redraw
    def poll(self) -> bool:
        """Redraw what changed in the session since the last call; True if anything did."""
        s = self.session
        if s.version == self._seen:
            return False
        self._seen = s.version
        shown = s.shown
        if shown is not None and id(shown) != self._shown_id:
            self._shown_id = id(shown)
            self._draw_diagram(shown)
            point = s.point
            if point is not None and not shown.coarse and point.params is not shown.params:
                # the clicked cell follows the new parameters
                self.tap(point.f, point.gamma)
                return True
        if s.point is not None and id(s.point) != self._point_id:
            self._point_id = id(s.point)
            self._draw_point(s.point)
        if id(s.onsets) != self._onsets_id:
            self._onsets_id = id(s.onsets)
            self._draw_onsets(s.onsets)
        for name, pane in self.messages.items():
            if name in ("export",):
                continue
            text = s.errors.get(name, "")
            if pane.object != _msg_html(text):
                pane.object = _msg_html(text)
        self._draw_status()
        return True

    def _draw_diagram(self, shown) -> None:
        from ..plotting.diagram import diagram_colours

        ds = shown.ds
        data = diagram_data(ds)
        old = set(self.sources["image"].data)
        self.sources["image"].data = data
        if set(data) != old:  # a dataset with (or without) attractors / observables
            from .figures import hover_tooltips

            hover = self.fig.select_one({"name": "diagram_hover"})
            hover.tooltips, hover.formatters = hover_tooltips(data)
        ov = overlay_data(ds, shown.params)
        self.sources["lid_model"].data = ov["lid_model"]
        self.sources["lid_analytic"].data = ov["lid_analytic"]
        self.sources["edges"].data = ov["edges"]
        self.legend.object = legend_html(diagram_colours(ds)[1], self.session.onsets)

    def _draw_point(self, point) -> None:
        d = trajectory_data(point.trajectory)
        for key in ("lines", "impacts", "sticks"):
            self.traj_sources[key].data = d[key]
        r = point.result
        k = r.attractor_period if r.attractor_period is not None else "-"
        self.traj_fig.title.text = (
            f"f = {point.f:.6g} Hz, Γ = {point.gamma:.6g}: {r.state}, period {k}, "
            f"class {r.orbit_class or '-'}"
        )
        self.point.object = point_html(point)
        if point.strip is not None:
            self.strip_sources["points"].data = strip_data(point.strip)
            self.strip_sources["cursor"].location = point.gamma
            self.strip_fig.title.text = f"impacts against Γ at f = {point.f:.6g} Hz"
        self.sources["marker"].data = {"f": [point.f], "gamma": [point.gamma]}
        self.downloads["point"].disabled = False

    def _draw_onsets(self, onsets) -> None:
        cols: dict[str, list] = {k: [] for k in ("f", "gamma", "lo", "hi", "state", "colour")}
        for o in onsets:
            for f, g, e in zip(o["f"], o["gamma"], o["err"]):
                cols["f"].append(float(f))
                cols["gamma"].append(float(g))
                cols["lo"].append(float(g - e))
                cols["hi"].append(float(g + e))
                cols["state"].append(o["state"])
                cols["colour"].append(o["colour"])
        self.sources["onsets"].data = cols
        if self.session.shown is not None:
            from ..plotting.diagram import diagram_colours

            entries = diagram_colours(self.session.shown.ds)[1]
            self.legend.object = legend_html(entries, onsets)

    def _draw_status(self) -> None:
        s = self.session
        pr = s.progress
        shown = s.shown
        parts = []
        if shown is not None:
            nf, ng = shown.ds["state"].shape
            what = "coarse" if shown.coarse else "diagram"
            t = f" in {shown.seconds:.2f} s" if shown.seconds else ""
            parts.append(f"{what} {nf} x {ng} cells shown{t}")
        if pr.phase in ("coarse", "refine", "queued"):
            pct = 100.0 * pr.done / pr.total if pr.total else 0.0
            word = {"coarse": "coarse pass", "refine": "refining", "queued": "starting"}[pr.phase]
            parts.append(f"{word}: {pct:.0f} %")
            self.progress.visible = True
            self.progress.value = int(pct) if pr.phase == "refine" else -1
        else:
            self.progress.visible = False
            if pr.phase in ("failed", "cancelled") and pr.message:
                parts.append(pr.message)
        if s.observations_name:
            parts.append(f"observations: {html.escape(s.observations_name)}")
        state = "busy" if s.busy else "idle"
        self.status.object = (
            f'<div class="wg-status-text" data-state="{state}" style="font-size:13px">'
            + html.escape(" · ".join(parts))
            + "</div>"
        )


def _range_text(a) -> str:
    """``start:stop:step`` text of an evenly spaced axis (or its only value)."""
    import numpy as np

    a = np.asarray(a, dtype=float)
    if a.size == 1:
        return f"{a[0]:g}"
    step = (a[-1] - a[0]) / (a.size - 1)
    return f"{a[0]:.10g}:{a[-1]:.10g}:{step:.10g}"


def _blank_dataset(s: Session):
    """An all-'no detachment' diagram on the coarse grid, shown before the first result."""
    import numpy as np
    import xarray as xr

    from .session import coarse_axes

    f, g = coarse_axes(s.f, s.gamma, s.coarse_cells)
    shape = (f.size, g.size)
    z = np.zeros(shape, dtype="int16")
    return xr.Dataset(
        {
            "state": (("f", "gamma"), z.astype("int8")),
            "stick_period": (("f", "gamma"), z - 1),
            "attractor_period": (("f", "gamma"), z - 1),
            "lid_contact": (("f", "gamma"), z.astype(bool)),
            "lyapunov": (("f", "gamma"), np.full(shape, np.nan)),
        },
        coords={"f": f, "gamma": g, "gamma_tilde": ("f", s.params.gamma_tilde(f))},
    )

"""The page (Dash): the loop's settings, grouped as the table groups them, and on every change
the run, its plots, metrics and bounds; pin, tune, downloads.

Why Dash: its callbacks are plain Python functions of the page's values, its dcc.Graph is
plotly.js (fast redraws of typed arrays), dcc.Store keeps each browser session's state in
that browser, and dcc.Download sends files made in memory; no JavaScript is written here.

A session's state is its browser's: the fields themselves, the store `run` (the settings of
the last good run) and `pinned` (the settings of the pinned run, re-run to draw it), `job`
(the id of its tune). The server keeps no state of a session beyond its tune jobs
(fxsmc.app.tune_job). Every callback turns a failure into one line on the page.
"""
import logging
import math
from html import escape

from fxsmc import extras
from fxsmc.app import controls, loop, tune_job
from fxsmc.campaigns.tune import OBJECTIVES, TuneError
from fxsmc.engines.trace import Diverged
from fxsmc.parameters import ParameterError

LOG = logging.getLogger("fxsmc.app")
# ids' types: a row with a slider has its own, so that its callback (MATCH) finds all three
FIELD, MESSAGE = "field", "message"
SLIDER, SLIDER_FIELD, SLIDER_MESSAGE = "slider", "slider-field", "slider-message"
# The loop the page serves: the single-link loop (fxsmc.app.loop, the default), or an SSP's
# (fxsmc.app.ssp_loop.SspLoop); both answer the page's questions under the same names.
LOOP = loop


def downloads():
    return {f"download-{i}": name for i, name in enumerate(LOOP.download_names())}


def dash_modules():
    extras.require_all(("dash", "plotly"), "fxsmc app")
    import dash
    return dash


# -- the layout ------------------------------------------------------------------------------
def _field(row, value):
    dash = dash_modules()
    dcc, html = dash.dcc, dash.html
    slid = row.name in controls.SPANS
    fid = {"type": SLIDER_FIELD if slid else FIELD, "name": row.name}
    if row.kind in ("choice", "bool"):
        choices = row.choices if row.kind == "choice" else ("true", "false")
        box = dcc.Dropdown(id=fid, options=list(choices), clearable=False,
                           value=controls.text_of(row, value), style={"width": "13em"})
    else:
        box = dcc.Input(id=fid, type="text", debounce=True, value=controls.text_of(row, value),
                        style={"width": "7em"})
    cells = [box]
    if slid:
        low, high, step = controls.slider_range(row.name)
        cells.append(dcc.Slider(
            id={"type": SLIDER, "name": row.name}, min=low, max=high, step=step,
            value=controls.position_of(row.name, value), marks=controls.marks(row.name),
            allow_direct_input=False, updatemode="mouseup", className="slider"))
    # Few components per row, its texts plain strings: the page's every exchange costs
    # each component a check (Dash's renderer), so a row is five of them, not eleven.
    symbol = f"{row.symbol}  " if row.symbol else ""
    unit = f" [{row.unit}]" if row.unit else ""
    return html.Div([
        html.Div(f"{symbol}{row.name}{unit}    {row.valid}", className="label",
                 title=row.description),
        *cells,
        html.Div(row.description, className="description"),
        html.Div("", id={"type": SLIDER_MESSAGE if slid else MESSAGE, "name": row.name},
                 className="message")],
        className="row")


def _groups(values):
    html = dash_modules().html
    return [html.Details([html.Summary(title)] + [_field(p, values[p.name]) for p in rows],
                         open=is_open) for title, rows, is_open in LOOP.groups()]


def _tune_panel():
    dash = dash_modules()
    dcc, html = dash.dcc, dash.html
    return html.Details([
        html.Summary("fxsmc tune: search the law's gains from these settings"),
        html.Div([
            html.Label(["objective ", dcc.Dropdown(id="tune-objective", options=list(OBJECTIVES),
                                                   value="IAE", clearable=False,
                                                   style={"width": "8em"})]),
            html.Label(["max peak |u| [N m] ", dcc.Input(id="tune-max-peak-u", type="text",
                                                         value="", style={"width": "6em"})]),
            html.Label(["max TV(u) ", dcc.Input(id="tune-max-tv", type="text", value="",
                                                style={"width": "6em"})]),
            html.Label(["budget ", dcc.Input(id="tune-budget", type="text", value="200",
                                             style={"width": "5em"})]),
            html.Label(["seed ", dcc.Input(id="tune-seed", type="text", value="0",
                                           style={"width": "4em"})]),
            dcc.Checklist(id="tune-guaranteed", options=[
                {"label": " only guaranteed settings (Theorem 3.6)", "value": "yes"}], value=[]),
            html.Label(["vary (NAME=LO:HI, ...; empty: λ1, λ2, σ, k3, γ) ",
                        dcc.Input(id="tune-vary", type="text", value="",
                                  style={"width": "24em"})]),
        ], className="tune-options"),
        html.Button("run the tune", id="tune-start"),
        html.Button("load its best setting", id="tune-load", disabled=True),
        html.Progress(id="tune-bar", value="0", max="1"),
        html.Span("", id="tune-status"),
        dcc.Interval(id="tune-poll", interval=500, disabled=True),
    ], open=False)


def layout():
    dash = dash_modules()
    dcc, html = dash.dcc, dash.html
    values = LOOP.source_values(LOOP.default_source)
    return html.Div([
        html.H2("fxsmc: fixed-time sliding-mode control, live"),
        html.Div([
            html.Label(["start from ", dcc.Dropdown(
                id="source", options=[{"label": v, "value": k} for k, v in
                                      LOOP.sources().items()],
                value=LOOP.default_source, clearable=False, style={"width": "44em"})]),
            *(html.Div(_field(row, values[row.name]), className="law")
              for row in LOOP.header_rows()),
        ], className="top"),
        html.Div([
            html.Div(_groups(values), className="settings"),
            html.Div([
                html.Div(id="status", className="status"),
                html.Div([html.Button("pin this run", id="pin"),
                          html.Button("unpin", id="unpin"),
                          html.Span("", id="pinned-label")], className="buttons"),
                dcc.Graph(id="graph", config={"displaylogo": False},
                          figure={"data": [], "layout": {"height": 760}}),
                html.P(LOOP.DISPLAY_NOTE, className="note"),
                html.Div([dcc.Markdown(metrics_table(), id="metrics",
                                       dangerously_allow_html=True),
                          dcc.Markdown("", id="bounds", dangerously_allow_html=True)],
                         className="tables"),
                html.Div(["download: "] + [html.Button(name, id=key) for key, name in
                                           downloads().items()], className="downloads"),
                dcc.Download(id="download"),
                _tune_panel(),
            ], className="results"),
        ], className="main"),
        dcc.Store(id="run", storage_type="memory"),
        dcc.Store(id="pinned", storage_type="memory"),
        dcc.Store(id="job", storage_type="memory"),
    ])


CSS = """
body { font-family: sans-serif; font-size: 13px; margin: 8px 16px; }
.top { display: flex; gap: 2em; align-items: flex-start; }
.main { display: flex; gap: 1em; }
.settings { width: 40%; max-height: 92vh; overflow-y: auto; }
.slider { box-sizing: border-box; min-width: 0; padding: 0 16px 0 6px; }  /* end marks overhang */
.results { width: 60%; }
.row { border-bottom: 1px solid #eee; padding: 3px 0; display: grid;
       grid-template-columns: auto 1fr; column-gap: 8px; align-items: center; }
.label { white-space: pre; font-weight: bold; }
.label, .description, .message { grid-column: 1 / -1; }
.description { color: #666; font-size: 11px; }
.message { color: #c00; font-weight: bold; }
.status { min-height: 2.5em; }
.status.error { color: #c00; font-weight: bold; }
.tables { display: flex; gap: 2em; }
table { border-collapse: collapse; } td, th { border: 1px solid #ddd; padding: 2px 6px; }
.downloads button, .buttons button { margin: 2px; }
summary { font-weight: bold; cursor: pointer; margin-top: 6px; }
"""


def make_app(ssp_path=None):
    """The Dash app of the single-link loop, or of the SSP at `ssp_path`."""
    global LOOP
    dash = dash_modules()
    LOOP = loop
    if ssp_path is not None:
        from fxsmc.app.ssp_loop import SspLoop
        LOOP = SspLoop(ssp_path)
    app = dash.Dash(__name__, title="fxsmc app", update_title=None,
                    serve_locally=True, compress=False, eager_loading=True)
    app.index_string = app.index_string.replace("{%css%}", "{%css%}<style>" + CSS + "</style>")
    app.layout = layout()
    _callbacks(app, dash)
    return app


# -- the callbacks ---------------------------------------------------------------------------
class _PageError(Exception):
    """A request the page cannot serve (no tune result to load): one line on the page."""


def cell(table, key):
    """The id of a metric's cell: 'metric-IAE', 'pinned-settling_0p05' (no '.' in ids)."""
    return f"{table}-{key.replace('.', 'p')}"


def _table(head, rows):
    """An HTML table of `rows` [[(text, cell id or None)]] under the header `head`, for a
    dcc.Markdown: a whole table is one component and one output, so that a run's exchange
    costs the page a few updates, not one per cell (Dash's renderer checks every component
    on the page for each updated output)."""
    def td(text, key):
        return f'<td id="{key}">{escape(text)}</td>' if key else f"<td>{escape(text)}</td>"
    return ("<table><thead><tr>" + "".join(f"<th>{escape(h)}</th>" for h in head)
            + "</tr></thead><tbody>" + "".join(
                "<tr>" + "".join(td(*c) for c in r) + "</tr>" for r in rows)
            + "</tbody></table>")


def metrics_table(mine=None, theirs=None):
    """The metrics table: this run's and the pinned run's {key: text} (None: empty)."""
    return _table(("metric", "this run", "pinned run"), [
        [(label, None), ((mine or {}).get(k, ""), cell("metric", k)),
         ((theirs or {}).get(k, ""), cell("pinned", k))] for k, label in LOOP.metric_labels()])


def bounds_table(values):
    """The theorems' bounds for `values`, as `fxsmc bounds` prints them: whose bounds they
    are (the running law's, another law's), then the table."""
    rows = LOOP.run_bounds(values)
    return (f'<p id="bounds-law">{escape(LOOP.bounds_note(rows))}</p>'
            + _table(("bound", "theorem", "value (fxsmc bounds)", "meaning"), [
                [(n, None), (th, None), (text, f"bound-{n}"), (meaning, f"meaning-{n}")]
                for n, th, text, meaning in LOOP.bound_rows(rows)]))


def _run_status(r):
    return (f"ran {len(r.trace['time'])} control steps of {r.values['step']:g} s on the "
            f"{r.engine} engine in {1000 * r.seconds:.1f} ms (law {LOOP.status_law(r.values)})")


def _callbacks(app, dash):
    """Three kinds of callback, so that a slider's move costs one small exchange and one
    run: each row keeps its own slider, field and message in step (MATCH: it touches that
    row only), the run reads every field (ALL) and writes only the plots, the metrics table,
    the status and the store `run`, and a new source (or the tune's best) rewrites every
    row. Each output a response sets costs the page one pass over all its components
    (Dash's renderer), hence the few outputs and components."""
    from dash import ALL, MATCH, Input, Output, State, ctx, no_update
    from dash.exceptions import PreventUpdate

    def row_of(item):
        return LOOP.row(item["name"])

    @app.callback(Output({"type": MESSAGE, "name": MATCH}, "children"),
                  Input({"type": FIELD, "name": MATCH}, "value"), prevent_initial_call=True)
    def check_field(text):
        return _message(row_of(ctx.triggered_id), text)

    @app.callback(Output({"type": SLIDER_FIELD, "name": MATCH}, "value"),
                  Output({"type": SLIDER, "name": MATCH}, "value"),
                  Output({"type": SLIDER_MESSAGE, "name": MATCH}, "children"),
                  Input({"type": SLIDER, "name": MATCH}, "value"),
                  Input({"type": SLIDER_FIELD, "name": MATCH}, "value"),
                  prevent_initial_call=True)
    def sync_row(position, text):
        row = row_of(ctx.triggered_id)
        message = _message(row, text)
        if ctx.triggered_id["type"] == SLIDER_FIELD:        # typed: move the slider
            if message:
                return no_update, no_update, message
            return no_update, controls.position_of(row.name, row.parse(text)), ""
        # the slider moved; unless the field already says where it is (a new source
        # moved both), the field takes the slider's value
        if not message and controls.position_of(row.name, row.parse(text)) == position:
            raise PreventUpdate
        return controls.text_of(row, controls.value_of(row.name, position)), no_update, ""

    every = [({"type": FIELD, "name": ALL}), ({"type": SLIDER_FIELD, "name": ALL})]

    @app.callback(Output(every[0], "value", allow_duplicate=True),
                  Output(every[1], "value", allow_duplicate=True),
                  Output({"type": SLIDER, "name": ALL}, "value", allow_duplicate=True),
                  Output({"type": MESSAGE, "name": ALL}, "children", allow_duplicate=True),
                  Output({"type": SLIDER_MESSAGE, "name": ALL}, "children",
                         allow_duplicate=True),
                  Output("status", "children", allow_duplicate=True),
                  Output("status", "className", allow_duplicate=True),
                  Input("source", "value"), Input("tune-load", "n_clicks"), State("job", "data"),
                  prevent_initial_call=True)
    def new_source(source, _load, job):
        try:
            values = (_best_values(job) if ctx.triggered_id == "tune-load"
                      else LOOP.source_values(source))
        except Exception as exc:                # an SSP set that does not read, no tune
            return (*([no_update] * len(ctx.outputs_list[i]) for i in range(5)),
                    _line(exc), "status error")
        lists = [[controls.text_of(row_of(o["id"]), values[o["id"]["name"]])
                  for o in ctx.outputs_list[0]],
                 [controls.text_of(row_of(o["id"]), values[o["id"]["name"]])
                  for o in ctx.outputs_list[1]],
                 [controls.position_of(o["id"]["name"], values[o["id"]["name"]])
                  for o in ctx.outputs_list[2]],
                 [""] * len(ctx.outputs_list[3]), [""] * len(ctx.outputs_list[4])]
        return (*lists, no_update, no_update)

    @app.callback(
        output=dict(figure=Output("graph", "figure"),
                    metrics=Output("metrics", "children"),
                    status=Output("status", "children"),
                    status_class=Output("status", "className"), run=Output("run", "data")),
        inputs=dict(plain=Input(every[0], "value"), slid=Input(every[1], "value"),
                    pinned=Input("pinned", "data")),
        state=dict(last=State("run", "data")))
    def update(plain, slid, pinned, last):
        # A moved slider reaches the run through its field (sync_row writes it): Dash
        # holds a callback back while another one that writes its inputs is under way.
        texts = {o["id"]["name"]: v for o, v in zip(ctx.inputs_list[0], plain)}
        texts.update({o["id"]["name"]: v for o, v in zip(ctx.inputs_list[1], slid)})
        kept = dict(figure=no_update, metrics=no_update, status_class="status error",
                    run=no_update)
        try:
            values, errors = LOOP.parse(texts)
            if errors:
                return dict(kept, status=next(iter(errors.values()))
                            + ": the plots show the last good run")
            if last and last["values"] == values and ctx.triggered_id != "pinned":
                # the page is back at the run it shows (a bad field corrected, a diverged
                # value undone): no new run, but the status is that run's again
                return dict(kept, status=last["status"], status_class="status ok")
            current = LOOP.run(values)
            shown = LOOP.run(pinned["values"]) if pinned else None
        except PreventUpdate:
            raise
        except (ParameterError, ArithmeticError, RuntimeError) as exc:
            # a combination the law refuses, a run that diverged (the engines' message
            # says where), an engine error: one line, the last good run stays
            text = _line(exc) if isinstance(exc, Diverged) else f"the run failed: {_line(exc)}"
            return dict(kept, status=f"{text}; the plots show the last good run")
        except Exception as exc:
            LOG.exception("the run failed")
            return dict(kept, status=f"the run failed: {_line(exc)}")
        status = _run_status(current)
        return dict(figure=LOOP.figure(current, shown),
                    metrics=metrics_table(LOOP.metric_texts(current.metrics),
                                          shown and LOOP.metric_texts(shown.metrics)),
                    status=status, status_class="status ok",
                    run={"values": values, "status": status})

    # The theorems' bounds follow in a callback of their own: the plots and the metrics
    # come back first.
    @app.callback(Output("bounds", "children"), Input("run", "data"))
    def show_bounds(run):
        if not run:
            raise PreventUpdate
        return bounds_table(run["values"])

    @app.callback(Output("pinned", "data"), Output("pinned-label", "children"),
                  Input("pin", "n_clicks"), Input("unpin", "n_clicks"), State("run", "data"),
                  prevent_initial_call=True)
    def pin(_pin, _unpin, run):
        if ctx.triggered_id == "unpin" or not run:
            return None, ""
        return run, LOOP.pin_label(run["values"])

    offered = downloads()

    @app.callback(Output("download", "data"), [Input(k, "n_clicks") for k in offered],
                  State("run", "data"), prevent_initial_call=True)
    def download(*args):
        run = args[-1]
        if not run or ctx.triggered_id not in offered:
            return no_update
        name = offered[ctx.triggered_id]
        try:
            data = LOOP.files(run["values"])[name]
        except Exception:
            LOG.exception("download failed")
            return no_update
        return dash.dcc.send_bytes(data, name)

    @app.callback(Output("job", "data"), Output("tune-poll", "disabled"),
                  Output("tune-status", "children", allow_duplicate=True),
                  Input("tune-start", "n_clicks"),
                  State("tune-objective", "value"), State("tune-max-peak-u", "value"),
                  State("tune-max-tv", "value"), State("tune-guaranteed", "value"),
                  State("tune-vary", "value"), State("tune-budget", "value"),
                  State("tune-seed", "value"), State("run", "data"),
                  prevent_initial_call=True)
    def start_tune(_n, objective, peak, tv, guaranteed, vary, budget, seed, run):
        if not run:
            return no_update, True, "no good run to start from"
        try:
            varies = [v.strip() for v in (vary or "").split(",") if v.strip()]
            key = tune_job.start(run["values"], objective, _number(peak, "max peak |u|"),
                                 _number(tv, "max TV(u)"), bool(guaranteed), varies,
                                 int(_number(budget, "budget")), int(_number(seed, "seed")),
                                 LOOP.engine(), scenario=LOOP.tune_scenario(),
                                 ssp=getattr(LOOP, "path", None))
        except (TuneError, ParameterError, ValueError, extras.MissingExtra) as exc:
            return no_update, True, f"tune: {exc}"
        return key, False, "tune: starting"

    @app.callback(Output("tune-status", "children"), Output("tune-bar", "value"),
                  Output("tune-bar", "max"), Output("tune-poll", "disabled",
                                                    allow_duplicate=True),
                  Output("tune-load", "disabled"),
                  Input("tune-poll", "n_intervals"), State("job", "data"),
                  prevent_initial_call=True)
    def poll_tune(_n, key):
        job = tune_job.get(key)
        if job is None:
            return "tune: no tune", "0", "1", True, True
        done, budget, best = job.progress()
        objective = job.problem.objective
        text = f"tune ({job.engine} engine): {done}/{budget} evaluations" + (
            f", best {objective} so far {best:.6g}" if best is not None else "")
        if job.done:
            if job.error:
                return f"tune: {job.error}", str(done), str(budget), True, True
            b = job.best
            text = (f"tune done: best of {budget} evaluations (evaluation {b['index']}): "
                    f"{objective} {float(b['row'][OBJECTIVES[objective]]):.6g}, peak |u| "
                    f"{float(b['row']['peak_u']):.6g}; " + ", ".join(
                        f"{n} = {v:.6g}" for n, v in b["varied"].items()))
            return text, str(budget), str(budget), True, False
        return text, str(done), str(budget), False, True


def _number(text, what):
    """A tune option's number, or None when left empty; ValueError naming it otherwise."""
    if text is None or not str(text).strip():
        if what in ("budget", "seed"):
            raise ValueError(f"{what}: give a number")
        return None
    try:
        x = float(text)
    except ValueError:
        raise ValueError(f"{what} = {text!r}: not a number") from None
    if not math.isfinite(x):
        raise ValueError(f"{what} = {text!r}: must be finite")
    return x


def _message(row, text):
    """The table's message for a field's text, or ''."""
    try:
        row.parse("" if text is None else str(text))
        return ""
    except ParameterError as exc:
        return str(exc)


def _line(exc):
    return str(exc).splitlines()[0] if str(exc) else type(exc).__name__


def _best_values(key):
    job = tune_job.get(key)
    if job is None or job.best is None:
        raise _PageError("no tune result to load")
    return job.best["values"]

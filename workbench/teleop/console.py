"""The keyboard console of `workbench teleop` (Textual): what the operator needs to see at all times
(axes, wrench, IO, the experiment's panel: attention or skill label, segments; the demonstration)
and the keys. Every key of the session's table (``keys.KEYS`` and the kit's) goes to the session,
which runs it in its own thread; the console only shows the session's status, refreshed ten times a
second. The experiment's parts come in its ``TeleopKit`` (the session's, unless one is given)."""

from __future__ import annotations

from rich.markup import escape
from textual.app import App, ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.screen import ModalScreen
from textual.widgets import Header, Static

from workbench.teleop.keys import help_rows, key_table

REFRESH_S = 0.1


def _literal(text: str) -> str:
    """Text shown as it is in Rich markup (a lone ``[`` too, which ``escape`` leaves)."""
    return text.replace("[", "\\[")


class HelpScreen(ModalScreen):
    BINDINGS = [Binding("escape,question_mark,q", "app.pop_screen", "close")]

    def __init__(self, kit):
        super().__init__()
        self.kit = kit

    def compose(self) -> ComposeResult:
        rows = "\n".join(f"  {_literal(key):>10s}  {escape(text)}" for key, text in help_rows(self.kit))
        yield Static(f"[b]workbench teleop: keys ({self.kit.kind} cell)[/b]\n\n{rows}\n\n  escape or ? closes this help",
                     id="help")


class TeleopConsole(App):
    TITLE = "workbench teleop"
    CSS = """
    #panels { height: 1fr; }
    .panel { border: round $accent; padding: 0 1; }
    #axes { width: 1fr; }
    #side { width: 1fr; }
    #demo { height: auto; border: round $success; padding: 0 1; }
    #message { height: auto; color: $warning; padding: 0 1; }
    #keys { height: auto; color: $text-muted; padding: 0 1; }
    #help { padding: 1 2; background: $panel; }
    """
    BINDINGS = [Binding("ctrl+c", "quit_session", "quit", priority=True)]

    def __init__(self, session, live: str = "", kit=None):
        super().__init__()
        self.session, self.live, self.kit = session, live, kit or session.kit
        self.sub_title = f"{self.kit.kind} cell"

    def compose(self) -> ComposeResult:
        yield Header()
        with Horizontal(id="panels"):
            yield Static(id="axes", classes="panel")
            with Vertical(id="side"):
                yield Static(id="wrench", classes="panel")
                yield Static(id="io", classes="panel")
                yield Static(id="attention", classes="panel")
        yield Static(id="demo")
        yield Static(id="message")
        yield Static(self._key_strip(), id="keys")

    def on_mount(self) -> None:
        self.refresh_status()
        self.set_interval(REFRESH_S, self.refresh_status)

    # -- keys -------------------------------------------------------------------------------------
    def on_key(self, event) -> None:
        if isinstance(self.screen, HelpScreen):
            return
        event.prevent_default()
        if event.key == "question_mark":  # once this key is handled: the help's own `?` would close it at once
            self.call_later(self.push_screen, HelpScreen(self.kit))
        elif event.key in self.session.keys:
            self.session.put(event.key)
        else:
            return
        event.stop()

    def action_quit_session(self) -> None:
        self.session.put("q")

    def _key_strip(self) -> str:
        keys = [k for k in key_table(self.kit.keys) if k.strip]
        strip = "  ".join(f"[b]{_literal(k.shown)}[/b] {k.command.replace('_', ' ')}" for k in keys)
        return strip + (f"  {self.kit.strip}" if self.kit.strip else "")

    # -- status -----------------------------------------------------------------------------------
    def refresh_status(self) -> None:
        s = self.session.status()
        if not s or not self.is_running:  # shutting down: the refresh timer outlives the panels
            return
        sel, main = s["selection"], self.screen_stack[0]  # the panels, also while the help is open
        main.query_one("#axes", Static).update(self._axes(s, sel))
        main.query_one("#wrench", Static).update(self._wrench(s))
        main.query_one("#io", Static).update(self._io(s, sel))
        main.query_one("#attention", Static).update(self.kit.panel(s, sel))  # the experiment's panel
        main.query_one("#demo", Static).update(self._demo(s))
        main.query_one("#message", Static).update(escape(s.get("message") or ""))

    @staticmethod
    def _axes(s, sel) -> str:
        lines = [f"[b]axes[/b]  step {s['step']}"]
        if "axes" not in s:
            return "\n".join(lines + ["", "(no demonstration: press n)"] +
                             [f"  {sel['manipulator']}.{sel['axis']} selected"])
        for name, axes in s["axes"].items():
            mark = "▶" if name == sel["manipulator"] else " "
            cells = "  ".join(f"[reverse]{a} {v:9.4f}[/reverse]" if name == sel["manipulator"] and a == sel["axis"]
                              else f"{a} {v:9.4f}" for a, v in axes.items())
            lines.append(f"{mark} {name:10s} {cells}")
        return "\n".join(lines)

    @staticmethod
    def _wrench(s) -> str:
        lines = ["[b]force (N, since the start)[/b]"]
        for name, f in s.get("wrench", {}).items():
            lines.append(f"  {name}: " + "  ".join(f"{k} {v:+.4f}" for k, v in zip("xyz", f)))
        return "\n".join(lines if len(lines) > 1 else lines + ["  -"])

    @staticmethod
    def _io(s, sel) -> str:
        lines = ["[b]IO[/b]  (o switches the selected one)"]
        for name, state in s.get("io", {}).items():
            lines.append(f"{'▶' if name == sel['io'] else ' '} {name}: {state}")
        if "io" not in s:
            lines.append(f"▶ {sel['io']}")
        return "\n".join(lines)

    def _demo(self, s) -> str:
        state = f"[b]recording demonstration {s['demo']}[/b]" if s["recording"] else \
            f"idle: press n to start demonstration {s['demo']}"
        return (f"{state}   operations {s.get('operations', 0)}   saved {s['saved']}   run {s['run_dir']}\n"
                f"{self.live}")

/**
 * What every kind's page (fluids.html, rigid.html) does with its link to the server:
 * the WebSocket, the `#connection` badge ("connected", or "reconnecting…" marked bad), and the
 * problems the server sent, each said where first, then what.
 */

import { Connection, wsUrl, type ConnectionHandlers } from "../connection";
import { $ } from "../dom";
import { describeProblem } from "../io/files";
import type { Problem } from "../protocol";

/** Show whether the page's WebSocket is up in its `#connection` badge. */
export function showConnection(up: boolean): void {
  const el = $("#connection");
  el.textContent = up ? "connected" : "reconnecting…";
  el.classList.toggle("bad", !up);
}

/** The page's WebSocket to the server it was served from; its badge says when it is down. */
export function pageConnection(handlers: Omit<ConnectionHandlers, "onClose">): Connection {
  return new Connection(wsUrl(location), { ...handlers, onClose: () => showConnection(false) });
}

/** The lines a list of problems is shown as ("line 3, <rigidbody> #1, attribute 'r': …"). */
export function problemLines(problems: readonly Problem[]): string[] {
  return problems.map(describeProblem);
}

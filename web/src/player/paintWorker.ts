/**
 * The painting worker: paints the pictures the page asks for (`painter.ts`)
 * and moves their pixels back.
 */

import { answer, Painter, type PaintReply, type PaintRequest } from "./painter";

/** This worker's side of its messages (the DOM types name the page's side only). */
const scope = globalThis as unknown as {
  onmessage: ((event: MessageEvent<PaintRequest>) => void) | null;
  postMessage(message: PaintReply, transfer: Transferable[]): void;
};

const painter = new Painter();
scope.onmessage = (event) => {
  const reply = answer(painter, event.data);
  if (reply) scope.postMessage(reply, [reply.pixels, reply.xy]);
};

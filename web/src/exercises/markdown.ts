/**
 * An exercise's instructions as HTML: Markdown (markdown-it) with $..$ and
 * $$..$$ maths typeset by KaTeX (@vscode/markdown-it-katex).
 *
 * The instructions come from exercise folders, which anyone may write: raw HTML
 * in them is shown as text, never as markup (markdown-it's `html: false`), links
 * to `javascript:`, `vbscript:`, `file:` and most `data:` addresses are not made
 * links (markdown-it's validateLink), and KaTeX runs untrusted (no \href,
 * \htmlClass...). A formula that does not parse is shown as its source, marked.
 */

import markdownIt, { type MarkdownIt } from "markdown-it";
import * as katexModule from "@vscode/markdown-it-katex";

type Plugin = (md: MarkdownIt, options?: { throwOnError?: boolean }) => unknown;

// The plugin is CommonJS with `exports.default`: bundlers hand over the function,
// Node's ES module loader the module object around it.
const imported = katexModule as unknown as { default: Plugin | { default: Plugin } };
const katexPlugin: Plugin = typeof imported.default === "function" ? imported.default : imported.default.default;

const md = markdownIt({ html: false, linkify: false, typographer: false }).use(katexPlugin, { throwOnError: false });

// Links leave the page in a new tab, without handing it a reference to this one.
const defaultLinkOpen = md.renderer.rules.link_open ?? ((tokens, idx, options, _env, self) => self.renderToken(tokens, idx, options));
md.renderer.rules.link_open = (tokens, idx, options, env, self) => {
  const token = tokens[idx]!;
  token.attrSet("target", "_blank");
  token.attrSet("rel", "noopener noreferrer");
  return defaultLinkOpen(tokens, idx, options, env, self);
};

/** The instructions' Markdown (with maths) as HTML that is safe to put into the page. */
export function renderInstructions(markdown: string): string {
  return md.render(markdown);
}

import { defineConfig } from "vitest/config";

// `npm run dev` serves the page with hot reload and forwards the API and the
// WebSocket to a `fosssim serve --no-browser --port 8000` running alongside.
const server = (globalThis as { process?: { env: Record<string, string | undefined> } }).process?.env.FOSSSIM_SERVER ?? "http://127.0.0.1:8000";

export default defineConfig({
  base: "./",
  build: {
    outDir: "dist",
    emptyOutDir: true,
    sourcemap: true,
    chunkSizeWarningLimit: 600,
    // The code editor (CodeMirror and its Python grammar) is a chunk of its own: it changes
    // less often than the page, so browsers keep it cached across versions. So are the
    // exercises' instructions (markdown-it and its parts, KaTeX): the rest of the page never
    // uses them, and they were two thirds of its chunk (366 of 554 kB).
    // Three pages: the particle workspace, the stable-fluids page and the rigid-body page.
    rolldownOptions: { input: { main: "index.html", fluids: "fluids.html", rigid: "rigid.html" }, output: { codeSplitting: { groups: [{ name: "codemirror", test: /node_modules[\\/](@codemirror|@lezer|codemirror|crelt|style-mod|w3c-keyname|@marijn)/ }, { name: "markdown", test: /node_modules[\\/](markdown-it|@vscode[\\/]markdown-it-katex|katex|mdurl|uc\.micro|linkify-it|punycode\.js|entities)[\\/]/ }] } } },
  },
  server: {
    proxy: {
      "/api": server,
      "/ws": { target: server.replace(/^http/, "ws"), ws: true },
    },
  },
  test: { include: ["tests/**/*.test.ts"], environment: "node" },
});

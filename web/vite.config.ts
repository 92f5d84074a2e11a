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
    // less often than the page, so browsers keep it cached across versions.
    // Two pages: the particle workspace and the stable-fluids page.
    rolldownOptions: { input: { main: "index.html", fluids: "fluids.html" }, output: { codeSplitting: { groups: [{ name: "codemirror", test: /node_modules[\\/](@codemirror|@lezer|codemirror|crelt|style-mod|w3c-keyname|@marijn)/ }] } } },
  },
  server: {
    proxy: {
      "/api": server,
      "/ws": { target: server.replace(/^http/, "ws"), ws: true },
    },
  },
  test: { include: ["tests/**/*.test.ts"], environment: "node" },
});

import { defineConfig } from "vitest/config";

// `npm run dev` serves the page with hot reload and forwards the API and the
// WebSocket to a `fosssim serve --no-browser --port 8000` running alongside.
const server = (globalThis as { process?: { env: Record<string, string | undefined> } }).process?.env.FOSSSIM_SERVER ?? "http://127.0.0.1:8000";

export default defineConfig({
  base: "./",
  build: { outDir: "dist", emptyOutDir: true, sourcemap: true, chunkSizeWarningLimit: 600 },
  server: {
    proxy: {
      "/api": server,
      "/ws": { target: server.replace(/^http/, "ws"), ws: true },
    },
  },
  test: { include: ["tests/**/*.test.ts"], environment: "node" },
});

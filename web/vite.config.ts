import { defineConfig } from "vitest/config";

// Everything is bundled into web/dist (no CDN, no network at run time). Paths
// are relative so the console works under any prefix `skywatch serve --web`
// mounts it at.
export default defineConfig({
  base: "./",
  build: {
    outDir: "dist",
    emptyOutDir: true,
    sourcemap: false,
    chunkSizeWarningLimit: 1500,
  },
  server: {
    // `npm run dev` against a running `skywatch serve` on 127.0.0.1:8080.
    proxy: {
      "/api": { target: "http://127.0.0.1:8080", ws: true },
    },
  },
  test: {
    include: ["src/**/*.test.ts"],
    environment: "node",
  },
});

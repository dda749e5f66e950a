// Copies the built uPlot of node_modules (installed from package-lock.json)
// into assets/vendor under versioned names; the Rust crate embeds them, so
// `cargo build` needs no npm. Run `npm ci && npm run build-assets` after
// changing the uPlot version, then update UPLOT_VERSION and the paths in
// src/assets.rs (a test checks they agree with the lockfile).
import { copyFileSync, mkdirSync, readFileSync, readdirSync, rmSync } from "node:fs";
import { dirname, join } from "node:path";
import { fileURLToPath } from "node:url";

const here = dirname(fileURLToPath(import.meta.url));
const pkg = join(here, "node_modules", "uplot");
const { version } = JSON.parse(readFileSync(join(pkg, "package.json"), "utf8"));
const out = join(here, "assets", "vendor");
mkdirSync(out, { recursive: true });
for (const f of readdirSync(out)) if (f.startsWith("uPlot-")) rmSync(join(out, f));
copyFileSync(join(pkg, "dist", "uPlot.iife.min.js"), join(out, `uPlot-${version}.iife.min.js`));
copyFileSync(join(pkg, "dist", "uPlot.min.css"), join(out, `uPlot-${version}.min.css`));
copyFileSync(join(pkg, "LICENSE"), join(out, "uPlot-LICENSE"));
console.log(`uPlot ${version} -> assets/vendor`);

// Helpers shared by the browser tests (viewer_test.mjs, playground_test.mjs):
// failure collection, command-line arguments and executable lookup.
import { accessSync, constants, statSync } from "node:fs";
import path from "node:path";

// check(condition, message) records a failed check; die(message) stops the
// test at once. Both prefix messages with the test's name.
export function checker(name) {
  const failures = [];
  return {
    failures,
    check(condition, message) {
      if (!condition) failures.push(message);
      return condition;
    },
    die(message) {
      console.error(`${name}: FAIL: ${message}`);
      process.exit(1);
    },
  };
}

// The value after `name` on the command line, or undefined.
export function argument(name) {
  const at = process.argv.indexOf(name);
  return at >= 0 && at + 1 < process.argv.length ? process.argv[at + 1] : undefined;
}

// The first of `names` that is an executable file: a path as given, or a
// program name looked up on PATH.
export function findExecutable(names) {
  for (const name of names) {
    if (name.includes("/")) {
      try { accessSync(name, constants.X_OK); return name; } catch { continue; }
    }
    for (const dir of (process.env.PATH || "").split(":")) {
      const candidate = path.join(dir || ".", name);
      try { accessSync(candidate, constants.X_OK); if (statSync(candidate).isFile()) return candidate; } catch { /* next */ }
    }
  }
  return undefined;
}

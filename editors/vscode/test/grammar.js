// Runs syntaxes/mesh.tmLanguage.json through the real TextMate engine (vscode-textmate with
// the Oniguruma regex engine, as VS Code does) and compares every token's scopes with what
// meshc's own parser says each token is.
//
// Usage: node test/grammar.js EXPECTED.json
// EXPECTED.json (written by tests/editors.rs): [{"file", "text", "tokens": [{"line", "start",
// "end", "scope"}]}], columns in UTF-16 units as JavaScript strings count them. Each character
// of each expected token must carry the expected scope; prints the count checked, exits 1 on
// any mismatch.
"use strict";
const fs = require("fs");
const path = require("path");
const vsctm = require("vscode-textmate");
const oniguruma = require("vscode-oniguruma");

async function main() {
  const expected = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
  const wasm = fs.readFileSync(path.join(path.dirname(require.resolve("vscode-oniguruma")), "onig.wasm"));
  await oniguruma.loadWASM(wasm.buffer);
  const registry = new vsctm.Registry({
    onigLib: Promise.resolve({
      createOnigScanner: (sources) => new oniguruma.OnigScanner(sources),
      createOnigString: (s) => new oniguruma.OnigString(s),
    }),
    loadGrammar: async (scopeName) => {
      if (scopeName !== "source.mesh") return null;
      const file = path.join(__dirname, "..", "syntaxes", "mesh.tmLanguage.json");
      return vsctm.parseRawGrammar(fs.readFileSync(file, "utf8"), file);
    },
  });
  const grammar = await registry.loadGrammar("source.mesh");
  let checked = 0;
  const failures = [];
  for (const doc of expected) {
    const lines = doc.text.split("\n");
    let stack = vsctm.INITIAL;
    // scopesAt[line][column] = the scopes of that character
    const scopesAt = lines.map((line) => {
      const r = grammar.tokenizeLine(line, stack);
      stack = r.ruleStack;
      const at = new Array(line.length);
      for (const t of r.tokens) {
        for (let c = t.startIndex; c < Math.min(t.endIndex, line.length); c++) at[c] = t.scopes;
      }
      return at;
    });
    for (const t of doc.tokens) {
      checked++;
      for (let c = t.start; c < t.end; c++) {
        const scopes = (scopesAt[t.line] || [])[c] || [];
        if (!scopes.includes(t.scope)) {
          const text = lines[t.line].slice(t.start, t.end);
          failures.push(`${doc.file}:${t.line + 1}:${t.start + 1}: \`${text}\` should be ${t.scope}, is ${scopes.join(" ")}`);
          break;
        }
      }
    }
  }
  for (const f of failures.slice(0, 40)) console.log(f);
  console.log(`checked ${checked} tokens in ${expected.length} files: ${failures.length} wrong`);
  process.exit(failures.length === 0 ? 0 : 1);
}

main().catch((e) => {
  console.error(e);
  process.exit(2);
});

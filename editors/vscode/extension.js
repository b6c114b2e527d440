// The VS Code client: starts `meshc lsp` (the path is the `meshc.path` setting) for .mesh files.
// Everything else (diagnostics, hover, inlay hints, quick fixes, formatting) is the server's.
const vscode = require("vscode");
const { LanguageClient } = require("vscode-languageclient/node");

let client;

function start() {
  const config = vscode.workspace.getConfiguration("meshc");
  const command = config.get("path") || "meshc";
  const budget = String(config.get("timeBudget") || 5);
  const server = { command, args: ["lsp", "--time-budget", budget] };
  client = new LanguageClient(
    "meshc",
    "meshc",
    { run: server, debug: server },
    { documentSelector: [{ scheme: "file", language: "mesh" }, { scheme: "untitled", language: "mesh" }] }
  );
  return client.start();
}

async function activate(context) {
  context.subscriptions.push(
    vscode.workspace.onDidChangeConfiguration(async (e) => {
      if (e.affectsConfiguration("meshc")) {
        if (client) {
          await client.stop();
        }
        await start();
      }
    })
  );
  await start();
}

function deactivate() {
  return client ? client.stop() : undefined;
}

module.exports = { activate, deactivate };

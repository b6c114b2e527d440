-- Run by tests/editors.rs in `nvim --headless` with editors/vim on the runtimepath: opens
-- $MESHC_NVIM_FILE (a model with a misspelt curve) through editors/vim's ftdetect, ftplugin,
-- syntax, compiler and lua/meshc.lua (which starts `$MESHC_BIN lsp`), and writes what Neovim
-- received to $MESHC_NVIM_OUT as JSON: the filetype, each line's syntax group, the LSP
-- diagnostics (vim.diagnostic.get), the quickfix list of `:make`, whether the diagnostics
-- cleared once the name was fixed in the buffer, and a hover result.
local out = {}

local function run()
  vim.cmd('filetype plugin on')
  vim.cmd('syntax on')
  require('meshc').setup({ cmd = { os.getenv('MESHC_BIN'), 'lsp' } })
  vim.cmd('edit ' .. vim.fn.fnameescape(os.getenv('MESHC_NVIM_FILE')))
  out.filetype = vim.bo.filetype
  out.commentstring = vim.bo.commentstring
  out.syntax = {}
  for l = 1, vim.fn.line('$') do
    local col = math.max(1, vim.fn.match(vim.fn.getline(l), '\\S') + 1)
    table.insert(out.syntax, vim.fn.synIDattr(vim.fn.synID(l, col, 1), 'name'))
  end

  -- The name a `vertex` line declares (line 5 of examples/plate.mesh: `vertex a (0, 0)`).
  out.declared = vim.fn.synIDattr(vim.fn.synID(5, 8, 1), 'name')
  out.received = vim.wait(30000, function() return #vim.diagnostic.get(0) > 0 end, 20)
  out.diagnostics = {}
  for _, d in ipairs(vim.diagnostic.get(0)) do
    table.insert(out.diagnostics, {
      lnum = d.lnum, col = d.col, end_lnum = d.end_lnum, end_col = d.end_col,
      severity = d.severity, message = d.message, source = d.source,
    })
  end

  vim.cmd('silent make')
  out.quickfix = {}
  for _, e in ipairs(vim.fn.getqflist()) do
    table.insert(out.quickfix, { lnum = e.lnum, col = e.col, type = e.type, text = e.text, valid = e.valid })
  end

  -- Fix the name in the buffer: Neovim sends the change, the server clears the diagnostic.
  local row = vim.fn.search('rigth', 'nw') - 1
  local line = vim.api.nvim_buf_get_lines(0, row, row + 1, false)[1]
  vim.api.nvim_buf_set_lines(0, row, row + 1, false, { (line:gsub('rigth', 'right')) })
  out.cleared = vim.wait(30000, function() return #vim.diagnostic.get(0) == 0 end, 20)

  local col = vim.api.nvim_buf_get_lines(0, row, row + 1, false)[1]:find('right') + 1
  local params = {
    textDocument = vim.lsp.util.make_text_document_params(),
    position = { line = row, character = col },
  }
  local responses = vim.lsp.buf_request_sync(0, 'textDocument/hover', params, 30000)
  for _, r in pairs(responses or {}) do
    if r.result then out.hover = r.result.contents.value end
    if r.err then out.hover_error = r.err.message end
  end
end

local ok, err = pcall(run)
if not ok then out.error = tostring(err) end
vim.fn.writefile({ vim.fn.json_encode(out) }, os.getenv('MESHC_NVIM_OUT'))
vim.cmd('qa!')

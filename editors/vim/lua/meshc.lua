-- Neovim's built-in LSP client for .mesh files, with the APIs of Neovim 0.7 and later:
--
--   require('meshc').setup()                                  -- `meshc` on PATH
--   require('meshc').setup({ cmd = { '/path/to/meshc', 'lsp' } })
--
-- One `meshc lsp` is started for the first .mesh buffer and attached to every later one.
local M = {}

function M.setup(opts)
  opts = opts or {}
  local cmd = opts.cmd or { 'meshc', 'lsp' }
  local client_id = nil
  vim.api.nvim_create_autocmd('FileType', {
    pattern = 'mesh',
    callback = function(args)
      if client_id == nil or vim.lsp.get_client_by_id(client_id) == nil then
        client_id = vim.lsp.start_client({
          name = 'meshc',
          cmd = cmd,
          root_dir = vim.fn.getcwd(),
          on_attach = opts.on_attach,
        })
      end
      if client_id then
        vim.lsp.buf_attach_client(args.buf, client_id)
      end
    end,
  })
end

return M

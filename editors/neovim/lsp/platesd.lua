-- The platesd language server for Neovim 0.11+ (`:help lsp-config`).
--
-- With this directory on 'runtimepath', enable it from init.lua:
--
--   vim.opt.runtimepath:append('/path/to/platesd/editors/neovim')
--   vim.lsp.enable('platesd')
--
-- and override any field with vim.lsp.config(), for instance:
--
--   vim.lsp.config('platesd', {
--     cmd = { '/path/to/platesd/target/release/platesd', 'lsp' },
--     init_options = { artefacts = 'never' },
--   })
--
-- `artefacts` says when the server writes a model's artefacts: 'onSave'
-- (default), 'onType' (after every edit that leaves the model without errors)
-- or 'never'. `:PlatesdArtefacts` changes it while the server runs and
-- `:PlatesdBuild` builds the current file (see ftplugin/plates.lua).

---@type vim.lsp.Config
return {
  cmd = { 'platesd', 'lsp' },
  filetypes = { 'plates' },
  root_markers = { '.git' },
  init_options = { artefacts = 'onSave' },
}

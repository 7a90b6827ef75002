-- Buffer settings for `.plates` files, and two commands that talk to the
-- platesd language server when it is attached (lsp/platesd.lua).

if vim.b.did_ftplugin then
  return
end
vim.b.did_ftplugin = 1

vim.bo.commentstring = '// %s'
vim.bo.comments = 's1:/*,mb:*,ex:*/,://'
vim.opt_local.formatoptions:remove('t')
vim.opt_local.formatoptions:append('croql')
-- Completion as you type (vim.lsp.completion with autotrigger) under
-- Neovim's default 'completeopt' (`menu,popup`) selects the first item and
-- inserts it as you keep typing: `contact(lid, ` became
-- `contact(box.1lid, box.1`. With `noselect` nothing is inserted until an
-- item is chosen; `menuone` shows a single match too. Local to the buffer
-- (Neovim 0.11 has a buffer-local 'completeopt').
vim.opt_local.completeopt = 'menuone,noselect,popup'

vim.b.undo_ftplugin = table.concat({
  'setlocal commentstring< comments< formatoptions< completeopt<',
  'silent! delcommand -buffer PlatesdBuild',
  'silent! delcommand -buffer PlatesdArtefacts',
}, ' | ')

-- Mirrors the `artefacts` initialization option of the server.
local ARTEFACTS = { 'onSave', 'onType', 'never' }

local function platesd_client(bufnr)
  local client = vim.lsp.get_clients({ bufnr = bufnr, name = 'platesd' })[1]
  if client == nil then
    vim.notify('platesd: the language server is not attached to this buffer', vim.log.levels.WARN)
  end
  return client
end

-- :PlatesdBuild — `workspace/executeCommand` `platesd.build` with the
-- buffer's URI, then the server's answer: a message string, or a table with
-- `message` and `ok = false` when the model has errors.
vim.api.nvim_buf_create_user_command(0, 'PlatesdBuild', function()
  local bufnr = vim.api.nvim_get_current_buf()
  local client = platesd_client(bufnr)
  if client == nil then
    return
  end
  local params = { command = 'platesd.build', arguments = { vim.uri_from_bufnr(bufnr) } }
  client:request('workspace/executeCommand', params, function(err, result)
    if err then
      vim.notify('platesd: build failed: ' .. tostring(err.message), vim.log.levels.ERROR)
      return
    end
    local message, level = 'platesd: build finished.', vim.log.levels.INFO
    if type(result) == 'string' and result ~= '' then
      message = result
    elseif type(result) == 'table' and type(result.message) == 'string' and result.message ~= '' then
      message = result.message
      if result.ok == false then
        level = vim.log.levels.WARN
      end
    end
    vim.notify(message, level)
  end, bufnr)
end, { desc = 'platesd: build the artefacts of this model' })

-- :PlatesdArtefacts {onSave|onType|never} — tells the running server through
-- `workspace/didChangeConfiguration`, as the VS Code extension does.
vim.api.nvim_buf_create_user_command(0, 'PlatesdArtefacts', function(opts)
  if not vim.tbl_contains(ARTEFACTS, opts.args) then
    vim.notify('platesd: artefacts must be one of ' .. table.concat(ARTEFACTS, ', '), vim.log.levels.ERROR)
    return
  end
  local client = platesd_client(vim.api.nvim_get_current_buf())
  if client == nil then
    return
  end
  local settings = { platesd = { artefacts = opts.args } }
  -- Kept on the client too, so that a `workspace/configuration` request gets the new value.
  client.settings = vim.tbl_deep_extend('force', client.settings or {}, settings)
  client:notify('workspace/didChangeConfiguration', { settings = settings })
end, {
  nargs = 1,
  complete = function()
    return ARTEFACTS
  end,
  desc = 'platesd: when the server writes artefacts',
})

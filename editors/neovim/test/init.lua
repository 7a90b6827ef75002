-- The init.lua of the headless completion test (completion.sh): the
-- README's Neovim setup, with the server binary from $PLATESD.
local here = vim.fn.fnamemodify(debug.getinfo(1, 'S').source:sub(2), ':p:h')
vim.opt.runtimepath:prepend(vim.fn.fnamemodify(here, ':h'))

vim.lsp.config('platesd', { cmd = { vim.env.PLATESD, 'lsp' } })
vim.lsp.enable('platesd')

-- Completion as you type, as the README suggests.
vim.api.nvim_create_autocmd('LspAttach', {
  callback = function(ev)
    vim.lsp.completion.enable(true, ev.data.client_id, ev.buf, { autotrigger = true })
  end,
})

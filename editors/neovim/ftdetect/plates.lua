-- `.plates` files are the platesd model language.
vim.filetype.add({ extension = { plates = 'plates' } })

" .mesh files are meshc models.
autocmd BufRead,BufNewFile *.mesh setfiletype mesh

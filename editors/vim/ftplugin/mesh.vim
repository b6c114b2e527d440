" .mesh files: `#` comments, four-space blocks, `gq` through `meshc fmt`, `:make` through
" `meshc check` (compiler/meshc.vim).
if exists('b:did_ftplugin')
  finish
endif
let b:did_ftplugin = 1

setlocal commentstring=#\ %s
setlocal comments=:#
setlocal expandtab shiftwidth=4 softtabstop=4
setlocal formatprg=meshc\ fmt\ -
compiler meshc

let b:undo_ftplugin = 'setlocal commentstring< comments< expandtab< shiftwidth< softtabstop< formatprg< makeprg< errorformat<'

" `:make` runs `meshc check --format short` on the current file; its lines are
" `file:line:column: error[E0202]: message` (or warning/note), read by this errorformat.
if exists('current_compiler')
  finish
endif
let current_compiler = 'meshc'

if exists(':CompilerSet') != 2
  command -nargs=* CompilerSet setlocal <args>
endif

CompilerSet makeprg=meshc\ check\ --format\ short\ %:S
CompilerSet errorformat=%f:%l:%c:\ %t%*[^:]:\ %m

" Vim syntax for .mesh files (meshc). The same classes as the VS Code grammar: statement
" keywords, other keywords, schemes, numbers, punctuation, comments.
if exists('b:current_syntax')
  finish
endif

syntax keyword meshStatement vertex curve surface volume
syntax keyword meshKeyword default constrain size scheme arc circle via center ccw cw normal
syntax keyword meshKeyword soft hard even min max loop hole corners angle hexable surfaces
syntax keyword meshScheme map submap triangle pave auto
syntax match meshNumber "\v(<|[-+])@<![-+]?<\d+(\.\d+)?([eE][-+]?\d+)?>"
syntax match meshOperator "->\|<=\|>=\|="
syntax match meshDeclared "\v(<(vertex|curve|surface|volume)\s+)@<=\h\w*"
syntax match meshComment "#.*$" contains=@Spell

highlight default link meshStatement Statement
highlight default link meshKeyword Keyword
highlight default link meshScheme Constant
highlight default link meshNumber Number
highlight default link meshOperator Operator
highlight default link meshDeclared Identifier
highlight default link meshComment Comment

let b:current_syntax = 'mesh'

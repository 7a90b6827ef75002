" Vim syntax file for the .plates language (platesd), contract v1.
" A fallback for when no tree-sitter parser is installed; the language server
" adds the rest (diagnostics, semantic information).

if exists('b:current_syntax')
  finish
endif

let s:cpo_save = &cpo
set cpo&vim

" Identifiers are [A-Za-z_][A-Za-z0-9_-]*: `-` (45) belongs to a word, so
" `my-tenon` is one name and not the joint `tenon`.
syntax iskeyword @,48-57,_,45

syntax case match

" Comments (block comments do not nest).
syntax keyword platesTodo contained TODO FIXME XXX NOTE
syntax match  platesLineComment  "//.*$" contains=platesTodo,@Spell
syntax region platesBlockComment start="/\*" end="\*/" contains=platesTodo,@Spell

" Strings: only \" and \\ are escapes; a string ends with its line.
syntax match  platesBadEscape contained /\\[^"\\]/
syntax match  platesEscape    contained /\\["\\]/
syntax region platesString start=/"/ skip=/\\\\\|\\"/ end=/"/ end=/$/ oneline contains=platesEscape,platesBadEscape

" Keywords (reserved) and the names that declarations introduce.
syntax keyword platesKeyword     tolerance sequence joints contact insertion output
" `units` is a match, not a keyword, so that the key pattern below (defined
" later, so it wins) takes `units:` in `import "a.obj" as a(units: m);`.
syntax match   platesKeyword     /\%([A-Za-z0-9_-]\)\@<!units\%([A-Za-z0-9_-]\)\@!/ nextgroup=platesUnitName skipwhite
syntax keyword platesInclude     import
syntax keyword platesInclude     as nextgroup=platesDeclName skipwhite
syntax keyword platesDeclaration plate module machine robot nextgroup=platesDeclName skipwhite
syntax keyword platesConstant    none default
syntax match   platesDeclName    contained /[A-Za-z_][A-Za-z0-9_-]*/
syntax match   platesUnitName    contained /\%(mm\|cm\|m\)\%([A-Za-z0-9_-]\)\@!/

" Contact types, joints, plate and insertion forms.
syntax keyword platesContactType face_to_face side_to_face edgewise side_to_side intersecting
syntax keyword platesJoint       dowel tenon dovetail finger halflap
syntax keyword platesForm        extrude loft cone direction

" `key: value` in argument lists.
syntax match platesKey /\%([A-Za-z0-9_-]\)\@<![A-Za-z_][A-Za-z0-9_-]*\ze\s*:/

" Plate references: IMPORT.INDEX, IMPORT.ID, IMPORT."ID", IMPORT.*
syntax match platesReference /\%([A-Za-z0-9_-]\)\@<![A-Za-z_][A-Za-z0-9_-]*\.\%(\d\+\%([A-Za-z0-9_-]\)\@!\|\*\|[A-Za-z_][A-Za-z0-9_-]*\|"\%([^"\\]\|\\.\)*"\)/

" Numbers 12, -0.5, 1e3, 2.5E-2, with a unit (mm cm m deg rad) and no space.
" Any other suffix is an error. Digits inside names (web_1, a-2) are not numbers.
syntax match platesNumber /\%([A-Za-z0-9_.-]\)\@<!-\=\%(\d\+\%(\.\d*\)\=\|\.\d\+\)\%([eE][+-]\=\d\+\)\=/ nextgroup=platesBadUnit,platesUnit
syntax match platesBadUnit contained /[A-Za-z_.][A-Za-z0-9_.]*/
syntax match platesUnit    contained /\%(mm\|cm\|m\|deg\|rad\)\%([A-Za-z0-9_.]\)\@!/

syntax match platesOperator /[=:]/
syntax match platesDelimiter /[;,.]/

highlight default link platesTodo        Todo
highlight default link platesLineComment Comment
highlight default link platesBlockComment Comment
highlight default link platesString      String
highlight default link platesEscape      SpecialChar
highlight default link platesBadEscape   Error
highlight default link platesKeyword     Keyword
highlight default link platesInclude     Include
highlight default link platesDeclaration StorageClass
highlight default link platesConstant    Constant
highlight default link platesDeclName    Function
highlight default link platesUnitName    Special
highlight default link platesContactType Type
highlight default link platesJoint       Function
highlight default link platesForm        Function
highlight default link platesKey         Identifier
highlight default link platesReference   Identifier
highlight default link platesNumber      Number
highlight default link platesUnit        Special
highlight default link platesBadUnit     Error
highlight default link platesOperator    Operator
highlight default link platesDelimiter   Delimiter

let b:current_syntax = 'plates'

let &cpo = s:cpo_save
unlet s:cpo_save

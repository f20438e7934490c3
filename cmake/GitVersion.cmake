# Runs at every build (`cmake -P`): writes OUT, a header defining CITYLOD_GIT_HASH as the commit of
# SOURCE_DIR, with "-dirty-<digest of the uncommitted changes>" when the tree has any. Outputs and
# resume journals carry this version, so two builds of different code never pass for one another,
# even without a commit in between. OUT is replaced only when it changes: an unchanged tree
# recompiles nothing.
execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse --short=12 HEAD
                OUTPUT_VARIABLE hash OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET
                RESULT_VARIABLE status)
if(NOT status EQUAL 0 OR NOT hash)
    set(hash "unknown")
else()
    execute_process(COMMAND git -C "${SOURCE_DIR}" diff HEAD --no-ext-diff --binary
                    OUTPUT_VARIABLE changes ERROR_QUIET)
    execute_process(COMMAND git -C "${SOURCE_DIR}" ls-files --others --exclude-standard
                    OUTPUT_VARIABLE untracked ERROR_QUIET)
    if(changes OR untracked)
        string(SHA256 digest "${changes}${untracked}")
        string(SUBSTRING "${digest}" 0 8 digest)
        set(hash "${hash}-dirty-${digest}")
    endif()
endif()
file(WRITE "${OUT}.tmp" "#define CITYLOD_GIT_HASH \"${hash}\"\n")
file(COPY_FILE "${OUT}.tmp" "${OUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUT}.tmp")

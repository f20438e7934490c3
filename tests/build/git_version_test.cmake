# cmake/GitVersion.cmake on a scratch repository: a clean tree gives the commit alone, an edit adds a
# digest that follows the edit, and an unchanged tree leaves the header untouched (no rebuild).
# Run: cmake -DSCRIPT=<cmake/GitVersion.cmake> -DWORK=<scratch folder> -P git_version_test.cmake
file(REMOVE_RECURSE "${WORK}")
file(MAKE_DIRECTORY "${WORK}/repo")
set(repo "${WORK}/repo")
set(header "${WORK}/version.h")

function(git)
    execute_process(COMMAND git -C "${repo}" -c user.name=test -c user.email=test@example.org ${ARGN}
                    RESULT_VARIABLE status OUTPUT_QUIET ERROR_QUIET)
    if(NOT status EQUAL 0)
        message(FATAL_ERROR "git ${ARGN} failed")
    endif()
endfunction()

function(version out)
    execute_process(COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${repo} -DOUT=${header} -P ${SCRIPT}
                    RESULT_VARIABLE status)
    if(NOT status EQUAL 0)
        message(FATAL_ERROR "GitVersion.cmake failed")
    endif()
    file(READ "${header}" text)
    string(REGEX MATCH "CITYLOD_GIT_HASH \"([^\"]*)\"" matched "${text}")
    set(${out} "${CMAKE_MATCH_1}" PARENT_SCOPE)
endfunction()

file(WRITE "${WORK}/nogit/keep" "")
# The scratch folder may lie inside a checkout (a build tree): git must not look above it.
execute_process(COMMAND ${CMAKE_COMMAND} -E env GIT_CEILING_DIRECTORIES=${WORK} ${CMAKE_COMMAND}
                        -DSOURCE_DIR=${WORK}/nogit -DOUT=${header} -P ${SCRIPT})
file(READ "${header}" text)
if(NOT text MATCHES "\"unknown\"")
    message(FATAL_ERROR "outside a repository the version must be unknown: ${text}")
endif()

git(init -q)
file(WRITE "${repo}/a.cpp" "int a;\n")
git(add a.cpp)
git(commit -q -m one)
execute_process(COMMAND git -C "${repo}" rev-parse --short=12 HEAD OUTPUT_VARIABLE commit
                OUTPUT_STRIP_TRAILING_WHITESPACE)
version(clean)
if(NOT clean STREQUAL commit)
    message(FATAL_ERROR "a clean tree must give the commit alone: '${clean}' vs '${commit}'")
endif()

file(TIMESTAMP "${header}" before "%s")
execute_process(COMMAND ${CMAKE_COMMAND} -E sleep 1.1)
version(again)
file(TIMESTAMP "${header}" after "%s")
if(NOT before STREQUAL after OR NOT again STREQUAL clean)
    message(FATAL_ERROR "an unchanged tree must not rewrite the header")
endif()

file(WRITE "${repo}/a.cpp" "int a = 1;\n")
version(edited)
if(NOT edited MATCHES "^${commit}-dirty-[0-9a-f]+$")
    message(FATAL_ERROR "an edit must mark the version: '${edited}'")
endif()
file(WRITE "${repo}/a.cpp" "int a = 2;\n")
version(edited_again)
if(edited_again STREQUAL edited OR NOT edited_again MATCHES "-dirty-")
    message(FATAL_ERROR "another edit must give another version: '${edited_again}'")
endif()

file(WRITE "${repo}/a.cpp" "int a;\n")
file(WRITE "${repo}/new.cpp" "int b;\n")
version(untracked)
if(NOT untracked MATCHES "-dirty-")
    message(FATAL_ERROR "a new file must mark the version: '${untracked}'")
endif()
file(REMOVE_RECURSE "${WORK}")

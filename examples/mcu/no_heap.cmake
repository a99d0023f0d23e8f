# Fails when the firmware links a heap, exception or RTTI machinery (cmake -DNM= -DELF= -DMAP= -P):
# by symbol (malloc and friends, _sbrk, operator new/new[]/delete, a thrown exception, type_info) and
# by the archive members the link took (newlib's allocator, abort, libstdc++'s exception support).
# The traps of no_heap.cpp (_malloc_r, _realloc_r, _free_r, abort) are the firmware's own, not these.
execute_process(COMMAND ${NM} ${ELF} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "no_heap: ${NM} ${ELF} failed")
endif()
set(forbidden "malloc|free|calloc|realloc|_sbrk|_sbrk_r|__malloc_lock|_Znwj|_Znaj|_ZnwjRKSt9nothrow_t|_ZnajRKSt9nothrow_t|_ZdlPv|_ZdaPv|__cxa_allocate_exception|__cxa_throw|__gxx_personality_v0|_ZTI[A-Za-z0-9_]*")
string(REGEX MATCHALL "[0-9a-f]* [TtWwVvDdBbRrU] (${forbidden})\n" found "${symbols}")
file(READ ${MAP} map)
string(REGEX MATCH "Archive member included[^\n]*\n(.*)\nDiscarded input sections" members "${map}")
string(REGEX MATCHALL "\\([a-z_-]*(mallocr|sbrkr|abort|signal|eh_[a-z_]*|functexcept|new_op[a-z]*|del_op[a-z]*)\\.o\\)" taken "${members}")
if(found OR taken)
  string(REPLACE ";" "" found "${found}")
  string(REPLACE ";" " " taken "${taken}")
  message(FATAL_ERROR "no_heap: the firmware links heap or exception code:\n${found}${taken}")
endif()
message(STATUS "no_heap: no heap, exception or RTTI code in ${ELF}")

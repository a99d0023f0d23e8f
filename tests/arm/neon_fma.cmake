# The conv kernel's vector code on aarch64 is NEON fused multiply-add on four floats (fmla vD.4s, ...):
# disassembles the probe (Network<DefaultSpec>::infer) and a control, the same unit compiled with
# -ffp-contract=off, which must have none, so that the check can tell the two apart.
# cmake -DOBJDUMP= -DPROBE= -DCONTROL= -P neon_fma.cmake
function(count_fmla object result)
  execute_process(COMMAND ${OBJDUMP} -d --no-show-raw-insn ${object} OUTPUT_VARIABLE text RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "neon_fma: ${OBJDUMP} -d ${object} failed")
  endif()
  string(REGEX MATCHALL "\tfmla\tv[0-9]+\\.4s" fmla "${text}")
  string(REGEX MATCHALL "\tfmul\tv[0-9]+\\.4s" fmul "${text}")
  list(LENGTH fmla n_fmla)
  list(LENGTH fmul n_fmul)
  set(${result} ${n_fmla} PARENT_SCOPE)
  set(${result}_fmul ${n_fmul} PARENT_SCOPE)
endfunction()
count_fmla(${PROBE} probe)
count_fmla(${CONTROL} control)
message(STATUS "neon_fma: Network<DefaultSpec>::infer has ${probe} fmla .4s and ${probe_fmul} fmul .4s; "
               "without contraction ${control} fmla .4s and ${control_fmul} fmul .4s")
# Every multiply-add of the kernel is one fmla: far more of them than plain vector multiplies.
if(probe LESS 100 OR probe LESS probe_fmul)
  message(FATAL_ERROR "neon_fma: the kernel does not use NEON fmla (${probe} fmla, ${probe_fmul} fmul)")
endif()
if(NOT control EQUAL 0)
  message(FATAL_ERROR "neon_fma: the -ffp-contract=off control still has ${control} fmla: the check cannot tell")
endif()

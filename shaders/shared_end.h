// Closes the block shared_begin.h opened.
#ifdef __cplusplus
}  // namespace sonovox::gpu::shader
#endif
#undef SVX_CONST

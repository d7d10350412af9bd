#pragma once
// The C interface of libtexflat_oiio, the loadable module through which texture/io/image_io.cpp
// reads and writes the image formats other than PNG with OpenImageIO. Debian's OpenImageIO
// links about 260 shared libraries (its codecs); loading them costs a process about half a
// second, so texflat loads the module only when such an image is read or written.
// Strings and buffers returned are malloc'ed: free them with texflat_oiio_free.
#include <cstddef>

extern "C" {

// Reads the first subimage of `path` (or, when bytes is not null, of the `size` bytes in
// memory, named `name` for the format: "memory.jpg", ...) as float values in [0,1] as stored
// (no colour conversion, straight alpha). Returns 0, or 1 with *error set.
int texflat_oiio_read(const char* path, const unsigned char* bytes, size_t size, int* width, int* height,
                      int* channels, float** pixels, char** error);

// Writes 8-bit (bits 8) or 16-bit (bits 16, native endianness) interleaved values to `path`,
// or to memory when out is not null (path then names the format: "memory.jpg"). srgb tags
// the colour space; quality is JPEG's. Returns 0, or 1 with *error set.
int texflat_oiio_write(const char* path, int width, int height, int channels, int bits, const void* data, int srgb,
                       int jpeg_quality, unsigned char** out, size_t* out_size, char** error);

void texflat_oiio_free(void* p);

typedef int (*texflat_oiio_read_fn)(const char*, const unsigned char*, size_t, int*, int*, int*, float**, char**);
typedef int (*texflat_oiio_write_fn)(const char*, int, int, int, int, const void*, int, int, unsigned char**, size_t*,
                                     char**);
typedef void (*texflat_oiio_free_fn)(void*);
}

/*
 * out/fileid.c - which file a name or an open descriptor is: its device and
 * inode.  Two names are the same file when these are equal, however they
 * are spelled (./a, a hard link, a symbolic link), so that an output that
 * is one of the inputs can be refused before it is written.
 */
#define _POSIX_C_SOURCE 200809L	/* fstat */

#include <sys/stat.h>

#include "ray.h"
#include "rayhdrs.h"

/*
 * The identity of the file that path names, or of the open descriptor fd
 * when path is NULL; -1 when there is none.
 */
int
file_id_get(const char *path, int fd, file_id_t *id)
{
	struct stat st;

	if (path ? stat(path, &st) != 0 : fstat(fd, &st) != 0)
		return -1;
	id->dev = (uintmax_t)st.st_dev;
	id->ino = (uintmax_t)st.st_ino;
	return 0;
}

/* Are a and b the same file? */
int
file_id_same(const file_id_t *a, const file_id_t *b)
{
	return a->dev == b->dev && a->ino == b->ino;
}

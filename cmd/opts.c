/*
 * cmd/opts.c - the command line parser of ray and ppmdiff, by the POSIX
 * getopt conventions: options grouped (-ls), values attached or apart
 * (-a4, -a 4, -p3,4), "--" ends the options, "-" is an operand; like GNU
 * getopt, operands and options may be mixed.  Long options (--help,
 * --version) are handed to the caller by name.  Our own, not getopt(3):
 * the same behaviour everywhere (BSD's does not mix operands and
 * options) and the programs' own messages.
 */
#include <string.h>

#include "ray.h"
#include "rayhdrs.h"

/* Begin parsing argv (argc words, the program's name first). */
void
opts_start(opts_t *s, int argc, char **argv)
{
	s->argc = argc;
	s->argv = argv;
	s->i = 1;
	s->pos = 0;
	s->ended = 0;
}

/*
 * The next item of the command line.  spec lists the option letters, each
 * followed by ':' when it takes a value.  Returns OPTS_END, OPTS_OPERAND
 * (*arg the operand), OPTS_OPTION (*opt the letter, *arg its value or
 * NULL), OPTS_LONG (*arg the word after "--"), OPTS_UNKNOWN (*opt the
 * letter) or OPTS_MISSING (*opt the letter whose value is missing).
 */
int
opts_next(opts_t *s, const char *spec, int *opt, const char **arg)
{
	const char *word, *found;
	int c;

	*opt = 0;
	*arg = NULL;
	if (s->pos == 0) {
		if (s->i >= s->argc)
			return OPTS_END;
		word = s->argv[s->i];
		if (s->ended || word[0] != '-' || word[1] == '\0') {
			s->i++;
			*arg = word;
			return OPTS_OPERAND;
		}
		if (word[1] == '-') {
			s->i++;
			if (word[2] == '\0') {
				s->ended = 1;
				return opts_next(s, spec, opt, arg);
			}
			*arg = word + 2;
			return OPTS_LONG;
		}
		s->pos = 1;
	}
	word = s->argv[s->i];
	c = (unsigned char)word[s->pos++];
	*opt = c;
	found = c == ':' ? NULL : strchr(spec, c);
	if (word[s->pos] == '\0') {
		s->i++;
		s->pos = 0;
	}
	if (found == NULL)
		return OPTS_UNKNOWN;
	if (found[1] != ':')
		return OPTS_OPTION;
	if (s->pos != 0) {		/* the rest of the word: -a4 */
		*arg = word + s->pos;
		s->i++;
		s->pos = 0;
	} else if (s->i < s->argc) {	/* the next word, whatever it is: -a 4 */
		*arg = s->argv[s->i++];
	} else {
		return OPTS_MISSING;
	}
	return OPTS_OPTION;
}
